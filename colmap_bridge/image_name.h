// Image names in COLMAP's files are paths relative to the images folder. A
// name that is absolute or climbs out with ".." would make every later step
// read (or write masks and depth maps) outside the project, so readers and
// writers refuse them.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "core/reconstruction.h"

namespace ento3d {

// False with the reason when `name` is empty, absolute, has an empty, "."
// or ".." component, a backslash or a control character.
bool IsSafeImageName(const std::string& name, std::string* reason);

// Throws FormatError "<context>: image name "<name>" <reason>".
void CheckImageName(const std::string& name, const std::string& context);

// The names of the reconstruction's images that are not regular files in
// `images_dir`, in image id order.
std::vector<std::string> MissingImages(const Reconstruction& reconstruction,
                                       const std::filesystem::path& images_dir);

// Throws FileError naming the folder, the count and the first few missing
// images when any is missing.
void CheckImagesExist(const Reconstruction& reconstruction,
                      const std::filesystem::path& images_dir);

}  // namespace ento3d
