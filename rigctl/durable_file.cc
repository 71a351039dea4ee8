#include "rigctl/durable_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <vector>

#include <openssl/evp.h>

#include "core/atomic_file.h"
#include "core/error.h"

namespace fs = std::filesystem;

namespace ento3d {
namespace {

[[noreturn]] void FailIo(const fs::path& path, const char* what) {
  throw FileError(StrCat(path.string(), ": ", what, " failed (",
                         std::strerror(errno),
                         "); check the disk is mounted, writable and not "
                         "full"));
}

}  // namespace

void SyncPath(const fs::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) FailIo(path, "open for fsync");
  const int result = ::fsync(fd);
  ::close(fd);
  if (result != 0) FailIo(path, "fsync");
}

void WriteFileDurably(const fs::path& path, const char* data, size_t size) {
  std::error_code ec;
  if (path.has_parent_path()) fs::create_directories(path.parent_path(), ec);
  const fs::path temporary = TemporaryPathFor(path);
  const int fd =
      ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) FailIo(temporary, "create");
  size_t written = 0;
  while (written < size) {
    const ssize_t n = ::write(fd, data + written, size - written);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      ::close(fd);
      fs::remove(temporary, ec);
      FailIo(temporary, "write");
    }
    written += static_cast<size_t>(n);
  }
  if (::fsync(fd) != 0) {
    ::close(fd);
    fs::remove(temporary, ec);
    FailIo(temporary, "fsync");
  }
  ::close(fd);
  if (::rename(temporary.c_str(), path.c_str()) != 0) {
    fs::remove(temporary, ec);
    FailIo(path, "rename");
  }
  SyncPath(path.has_parent_path() ? path.parent_path() : fs::path("."));
}

int RemoveStaleTemporaries(const fs::path& folder) {
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) return 0;
  int removed = 0;
  for (const auto& entry : fs::directory_iterator(folder, ec)) {
    if (entry.path().filename().string().find(".tmp-") == std::string::npos)
      continue;
    if (fs::remove(entry.path(), ec)) ++removed;
  }
  return removed;
}

std::string FileChecksum(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  Require<FileError>(static_cast<bool>(in), path.string(),
                     ": cannot be read for its checksum");
  EVP_MD_CTX* context = EVP_MD_CTX_new();
  EVP_DigestInit_ex(context, EVP_sha256(), nullptr);
  std::vector<char> buffer(1 << 16);
  while (in) {
    in.read(buffer.data(), buffer.size());
    EVP_DigestUpdate(context, buffer.data(), in.gcount());
  }
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned int length = 0;
  EVP_DigestFinal_ex(context, digest, &length);
  EVP_MD_CTX_free(context);
  static const char kHex[] = "0123456789abcdef";
  std::string text = "sha256:";
  for (unsigned int i = 0; i < length; ++i) {
    text += kHex[digest[i] >> 4];
    text += kHex[digest[i] & 15];
  }
  return text;
}

}  // namespace ento3d
