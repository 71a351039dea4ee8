// Base64 (RFC 4648, with padding) for inlining pictures and models.
#pragma once

#include <string>
#include <vector>

namespace ento3d {

std::string Base64Encode(const unsigned char* data, size_t size);
inline std::string Base64Encode(const std::string& bytes) {
  return Base64Encode(reinterpret_cast<const unsigned char*>(bytes.data()),
                      bytes.size());
}
inline std::string Base64Encode(const std::vector<unsigned char>& bytes) {
  return Base64Encode(bytes.data(), bytes.size());
}

}  // namespace ento3d
