// The specimens of a collection: the subfolders of a collection folder, or
// the folders named in a list file.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace ento3d {

struct SpecimenFolder {
  std::string name;            // unique within the collection (folder name)
  std::filesystem::path path;  // absolute
};

// True when `folder` looks like a specimen folder: it holds a rig.yaml, an
// images/ folder or a raw/ folder.
bool IsSpecimenFolder(const std::filesystem::path& folder);

// `collection` is either a folder whose direct subfolders are specimen
// folders (others, and hidden ones, are ignored), or a text file listing one
// specimen folder per line (relative paths are relative to the file's
// folder; blank lines and lines starting with '#' are ignored). Sorted by
// name. Throws FileError for a missing collection, a listed folder that does
// not exist or is not a specimen folder, or two specimens with one name.
std::vector<SpecimenFolder> FindSpecimens(
    const std::filesystem::path& collection);

// The folder where batch bookkeeping lives: COLLECTION/.ento3d-batch for a
// collection folder, LIST_FOLDER/.ento3d-batch for a list file.
std::filesystem::path BatchStateFolder(const std::filesystem::path& collection);

}  // namespace ento3d
