// NumPy .npz archives (a zip of .npy arrays), as the DTU/IDR/NeuS camera
// files use them. Entries may be stored or deflated (zlib); zip64 headers
// (which np.savez writes) are understood. Only the array types real camera
// files hold are supported: little-endian float32/float64, C order.
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace ento3d {

struct NpyArray {
  std::vector<size_t> shape;
  std::vector<double> values;  // C order, converted to double
};

// Throws FileError when unreadable, FormatError naming the file and the
// entry when the zip or an array is malformed or of an unsupported type.
// Keys are the entry names without ".npy".
std::map<std::string, NpyArray> ReadNpz(const std::filesystem::path& path);

// Parses one .npy file's bytes; `source` names it in errors.
NpyArray ParseNpy(const std::string& bytes, const std::string& source);

}  // namespace ento3d
