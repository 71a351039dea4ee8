// Atomic file output: everything is written to a temporary file beside the
// target and renamed over it only once complete, so a crash, a full disk or
// an exception never leaves a partial file or destroys the previous version.
#pragma once

#include <filesystem>
#include <functional>
#include <string>

namespace ento3d {

// Returns a unique temporary path in the same folder as `path`, keeping its
// extension ("cloud.ply" -> "cloud.tmp-1234-0.ply") so that libraries that
// pick a format by extension (OpenCV) still work.
std::filesystem::path TemporaryPathFor(const std::filesystem::path& path);

// Calls write(temporary_path), then renames the temporary file onto `path`.
// Creates the parent folder if needed. If write throws or leaves no file, the
// temporary file is removed and `path` is untouched; throws FileError when the
// rename fails.
void WriteAtomically(
    const std::filesystem::path& path,
    const std::function<void(const std::filesystem::path&)>& write);

// Writes `contents` to `path` atomically.
void WriteFileAtomically(const std::filesystem::path& path,
                         const std::string& contents);

// Throws FileError naming the path when it is missing or not a regular file
// (a folder, a device), with the fix in the message.
void RequireRegularFile(const std::filesystem::path& path);

// Reads a whole file; throws FileError naming it when it cannot be read.
std::string ReadFileToString(const std::filesystem::path& path);

}  // namespace ento3d
