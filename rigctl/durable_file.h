// Files that survive a power cut: written to a temporary name, flushed to the
// disk (fsync), renamed onto the target and the folder synced, so the target
// is either absent or complete, never half-written.
#pragma once

#include <filesystem>
#include <string>

namespace ento3d {

// Writes `size` bytes durably to `path`. Throws FileError naming the path.
void WriteFileDurably(const std::filesystem::path& path, const char* data,
                      size_t size);

// fsync of a file or folder; throws FileError naming it.
void SyncPath(const std::filesystem::path& path);

// Removes the temporary files a killed writer left in `folder` (names with
// ".tmp-" in them, as TemporaryPathFor makes); returns how many.
int RemoveStaleTemporaries(const std::filesystem::path& folder);

// "sha256:<64 hex digits>" of a file (verify with `sha256sum`). Throws
// FileError when it cannot be read.
std::string FileChecksum(const std::filesystem::path& path);

}  // namespace ento3d
