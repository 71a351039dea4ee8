#include "core/atomic_file.h"

#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include "core/error.h"

namespace fs = std::filesystem;

namespace ento3d {

fs::path TemporaryPathFor(const fs::path& path) {
  static std::atomic<unsigned> counter{0};
  const std::string stem = path.stem().string();
  const std::string unique =
      ".tmp-" + std::to_string(getpid()) + "-" + std::to_string(counter++);
  return path.parent_path() / (stem + unique + path.extension().string());
}

void WriteAtomically(const fs::path& path,
                     const std::function<void(const fs::path&)>& write) {
  std::error_code ec;
  if (path.has_parent_path() && !fs::exists(path.parent_path(), ec)) {
    fs::create_directories(path.parent_path(), ec);
    Require<FileError>(!ec, path.parent_path().string(),
                       ": cannot create folder (", ec.message(), ")");
  }
  const fs::path temporary = TemporaryPathFor(path);
  try {
    write(temporary);
  } catch (...) {
    fs::remove(temporary, ec);
    throw;
  }
  if (!fs::exists(temporary, ec)) {
    throw FileError(StrCat(path.string(), ": writing produced no file"));
  }
  fs::rename(temporary, path, ec);
  if (ec) {
    const std::string reason = ec.message();
    fs::remove(temporary, ec);
    throw FileError(
        StrCat(path.string(), ": cannot replace file (", reason, ")"));
  }
}

void WriteFileAtomically(const fs::path& path, const std::string& contents) {
  WriteAtomically(path, [&](const fs::path& temporary) {
    std::ofstream out(temporary, std::ios::binary);
    Require<FileError>(static_cast<bool>(out), temporary.string(),
                       ": cannot open for writing (", std::strerror(errno),
                       ")");
    out.write(contents.data(), static_cast<std::streamsize>(contents.size()));
    out.close();
    Require<FileError>(!out.fail(), temporary.string(),
                       ": write failed (disk full?)");
  });
}

void RequireRegularFile(const fs::path& path) {
  std::error_code ec;
  Require<FileError>(fs::exists(path, ec), path.string(), ": no such file");
  Require<FileError>(!fs::is_directory(path, ec), path.string(),
                     ": is a folder, expected a file");
  Require<FileError>(fs::is_regular_file(path, ec), path.string(),
                     ": is not a regular file");
}

std::string ReadFileToString(const fs::path& path) {
  RequireRegularFile(path);
  std::ifstream in(path, std::ios::binary);
  Require<FileError>(static_cast<bool>(in), path.string(),
                     ": cannot open for reading (", std::strerror(errno), ")");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  Require<FileError>(!in.bad(), path.string(), ": read failed");
  return buffer.str();
}

}  // namespace ento3d
