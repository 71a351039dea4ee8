#include "mesh/glb_io.h"

#include <cstdint>
#include <cstring>
#include <limits>

#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/mesh_topology.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace ento3d {
namespace {

constexpr uint32_t kMagic = 0x46546C67;      // "glTF"
constexpr uint32_t kChunkJson = 0x4E4F534A;  // "JSON"
constexpr uint32_t kChunkBin = 0x004E4942;   // "BIN\0"
constexpr int kFloat = 5126, kUnsignedByte = 5121, kUnsignedInt = 5125;
constexpr int kArrayBuffer = 34962, kElementArrayBuffer = 34963;
constexpr size_t kJsonEstimate = 1600;  // bytes; the JSON is small and fixed
constexpr double kMetresPerMillimetre = 0.001;

size_t Pad4(size_t n) { return (n + 3) & ~size_t(3); }

void AppendU32(std::string* out, uint32_t value) {
  out->append(reinterpret_cast<const char*>(&value), 4);
}

// Adds a buffer view holding `bytes` to `gltf` and the BIN chunk.
int AddView(const std::string& bytes, int target, std::string* bin,
            json* gltf) {
  const size_t offset = bin->size();
  bin->append(bytes);
  bin->resize(Pad4(bin->size()), '\0');
  (*gltf)["bufferViews"].push_back({{"buffer", 0},
                                    {"byteOffset", offset},
                                    {"byteLength", bytes.size()},
                                    {"target", target}});
  return static_cast<int>((*gltf)["bufferViews"].size()) - 1;
}

template <typename T>
std::string Bytes(const std::vector<T>& values) {
  return std::string(reinterpret_cast<const char*>(values.data()),
                     values.size() * sizeof(T));
}

std::vector<Eigen::Vector3f> ReadVec3(const char* data, size_t count) {
  std::vector<Eigen::Vector3f> out(count);
  for (size_t i = 0; i < count; ++i) {
    float xyz[3];
    std::memcpy(xyz, data + 12 * i, 12);
    out[i] = Eigen::Vector3f(xyz[0], xyz[1], xyz[2]);
  }
  return out;
}

uint32_t ReadU32(const std::string& data, size_t offset) {
  uint32_t value = 0;
  std::memcpy(&value, data.data() + offset, 4);
  return value;
}

}  // namespace

size_t GlbSizeBytes(size_t vertices, size_t faces, bool normals, bool colors) {
  const size_t bin =
      vertices * (12 + (normals ? 12 : 0) + (colors ? 4 : 0)) + faces * 12;
  return 12 + 8 + kJsonEstimate + 8 + Pad4(bin);
}

void WriteGlb(const fs::path& path, const TriangleMesh& mesh,
              const std::string& generator) {
  RequireValidMesh(mesh, path.string());
  Require(!mesh.faces.empty(), path.string(), ": no faces to write");
  const std::vector<Eigen::Vector3f> normals =
      mesh.normals.size() == mesh.vertices.size() ? mesh.normals
                                                  : ComputeVertexNormals(mesh);
  json gltf;
  // glTF's unit is the metre: the vertices stay in millimetres (exactly as
  // in mesh.ply) and the node scales them, so viewers show true size.
  gltf["asset"] = {{"version", "2.0"},
                   {"generator", generator},
                   {"extras",
                    {{"units", "millimetres"},
                     {"node_scale_to_metres", kMetresPerMillimetre}}}};
  gltf["scene"] = 0;
  gltf["scenes"] = json::array({{{"nodes", {0}}}});
  gltf["nodes"] = json::array(
      {{{"mesh", 0},
        {"name", "specimen"},
        {"scale",
         {kMetresPerMillimetre, kMetresPerMillimetre, kMetresPerMillimetre}}}});
  gltf["bufferViews"] = json::array();
  gltf["accessors"] = json::array();
  std::string bin;

  Eigen::Vector3f lo =
      Eigen::Vector3f::Constant(std::numeric_limits<float>::max());
  Eigen::Vector3f hi = -lo;
  for (const Eigen::Vector3f& v : mesh.vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  json attributes;
  const size_t n = mesh.vertices.size();
  auto add_accessor = [&](int view, int component, const char* type,
                          size_t count, bool normalized) {
    json accessor = {{"bufferView", view},
                     {"componentType", component},
                     {"count", count},
                     {"type", type}};
    if (normalized) accessor["normalized"] = true;
    gltf["accessors"].push_back(accessor);
    return static_cast<int>(gltf["accessors"].size()) - 1;
  };
  int view = AddView(Bytes(mesh.vertices), kArrayBuffer, &bin, &gltf);
  attributes["POSITION"] = add_accessor(view, kFloat, "VEC3", n, false);
  gltf["accessors"].back()["min"] = {lo.x(), lo.y(), lo.z()};
  gltf["accessors"].back()["max"] = {hi.x(), hi.y(), hi.z()};
  view = AddView(Bytes(normals), kArrayBuffer, &bin, &gltf);
  attributes["NORMAL"] = add_accessor(view, kFloat, "VEC3", n, false);
  if (mesh.colors.size() == n) {
    // VEC4 keeps each element 4-byte aligned, as glTF requires.
    std::vector<uint8_t> rgba(n * 4, 255);
    for (size_t i = 0; i < n; ++i)
      for (int k = 0; k < 3; ++k) rgba[4 * i + k] = mesh.colors[i][k];
    view = AddView(Bytes(rgba), kArrayBuffer, &bin, &gltf);
    attributes["COLOR_0"] = add_accessor(view, kUnsignedByte, "VEC4", n, true);
  }
  std::vector<uint32_t> indices;
  indices.reserve(mesh.faces.size() * 3);
  for (const Eigen::Vector3i& f : mesh.faces)
    for (int k = 0; k < 3; ++k) indices.push_back(static_cast<uint32_t>(f[k]));
  view = AddView(Bytes(indices), kElementArrayBuffer, &bin, &gltf);
  const int index_accessor =
      add_accessor(view, kUnsignedInt, "SCALAR", indices.size(), false);
  gltf["meshes"] =
      json::array({{{"name", "specimen"},
                    {"primitives", json::array({{{"attributes", attributes},
                                                 {"indices", index_accessor},
                                                 {"mode", 4}}})}}});
  gltf["buffers"] = json::array({{{"byteLength", bin.size()}}});

  std::string text = gltf.dump();
  text.resize(Pad4(text.size()), ' ');
  std::string out;
  out.reserve(12 + 8 + text.size() + 8 + bin.size());
  AppendU32(&out, kMagic);
  AppendU32(&out, 2);
  AppendU32(&out, static_cast<uint32_t>(12 + 8 + text.size() + 8 + bin.size()));
  AppendU32(&out, static_cast<uint32_t>(text.size()));
  AppendU32(&out, kChunkJson);
  out += text;
  AppendU32(&out, static_cast<uint32_t>(bin.size()));
  AppendU32(&out, kChunkBin);
  out += bin;
  WriteFileAtomically(path, out);
}

TriangleMesh ReadGlb(const fs::path& path) {
  RequireRegularFile(path);
  const std::string data = ReadFileToString(path);
  const std::string name = path.string();
  Require<FormatError>(data.size() >= 20, name, ": too short for a .glb");
  Require<FormatError>(ReadU32(data, 0) == kMagic, name,
                       ": not a glTF binary (bad magic)");
  Require<FormatError>(ReadU32(data, 4) == 2, name, ": glTF version ",
                       ReadU32(data, 4), " (only 2 is read)");
  Require<FormatError>(ReadU32(data, 8) == data.size(), name,
                       ": header length ", ReadU32(data, 8),
                       " differs from the file size ", data.size());
  const size_t json_length = ReadU32(data, 12);
  Require<FormatError>(ReadU32(data, 16) == kChunkJson &&
                           20 + json_length <= data.size() &&
                           json_length % 4 == 0,
                       name, ": the first chunk is not a valid JSON chunk");
  json gltf;
  try {
    gltf = json::parse(data.substr(20, json_length));
  } catch (const json::exception& e) {
    throw FormatError(StrCat(name, ": bad JSON chunk: ", e.what()));
  }
  const size_t bin_header = 20 + json_length;
  Require<FormatError>(bin_header + 8 <= data.size() &&
                           ReadU32(data, bin_header + 4) == kChunkBin,
                       name, ": no BIN chunk after the JSON chunk");
  const size_t bin_length = ReadU32(data, bin_header);
  Require<FormatError>(bin_header + 8 + bin_length == data.size(), name,
                       ": BIN chunk length ", bin_length,
                       " does not reach the end of the file");
  const char* bin = data.data() + bin_header + 8;
  TriangleMesh mesh;
  try {
    Require<FormatError>(gltf.at("asset").at("version") == "2.0", name,
                         ": asset.version is not 2.0");
    Require<FormatError>(
        gltf.at("buffers").at(0).at("byteLength") <= bin_length, name,
        ": buffer 0 is longer than the BIN chunk");
    const json& primitive = gltf.at("meshes").at(0).at("primitives").at(0);
    // Returns a pointer to an accessor's data after checking its bounds.
    auto accessor_data = [&](int index, int component, const char* type,
                             size_t element_size, size_t* count) {
      const json& accessor = gltf.at("accessors").at(index);
      Require<FormatError>(accessor.at("componentType") == component &&
                               accessor.at("type") == type,
                           name, ": accessor ", index, " is not ", type);
      const json& view =
          gltf.at("bufferViews").at(int(accessor.at("bufferView")));
      *count = accessor.at("count");
      const size_t offset = view.value("byteOffset", size_t(0)) +
                            accessor.value("byteOffset", size_t(0));
      Require<FormatError>(
          offset + *count * element_size <= bin_length &&
              *count * element_size <= size_t(view.at("byteLength")),
          name, ": accessor ", index, " reaches past its buffer view");
      return bin + offset;
    };
    const json& attributes = primitive.at("attributes");
    size_t n = 0;
    const char* positions =
        accessor_data(attributes.at("POSITION"), kFloat, "VEC3", 12, &n);
    mesh.vertices = ReadVec3(positions, n);
    // Our files say their vertices are in mm; any other glTF is in metres
    // times the first node's scale.
    const json extras = gltf.at("asset").value("extras", json::object());
    if (extras.value("units", std::string()) != "millimetres") {
      double scale = 1.0;
      if (gltf.contains("nodes") && !gltf["nodes"].empty() &&
          gltf["nodes"][0].contains("scale"))
        scale = gltf["nodes"][0]["scale"].at(0).get<double>();
      for (Eigen::Vector3f& v : mesh.vertices)
        v *= static_cast<float>(scale / kMetresPerMillimetre);
    }
    if (attributes.contains("NORMAL")) {
      size_t m = 0;
      const char* normals =
          accessor_data(attributes.at("NORMAL"), kFloat, "VEC3", 12, &m);
      Require<FormatError>(m == n, name, ": NORMAL count ", m, " != ", n);
      mesh.normals = ReadVec3(normals, n);
    }
    if (attributes.contains("COLOR_0")) {
      size_t m = 0;
      const char* rgba =
          accessor_data(attributes.at("COLOR_0"), kUnsignedByte, "VEC4", 4, &m);
      Require<FormatError>(m == n, name, ": COLOR_0 count ", m, " != ", n);
      mesh.colors.resize(n);
      for (size_t i = 0; i < n; ++i)
        for (int k = 0; k < 3; ++k)
          mesh.colors[i][k] = uint8_t(rgba[4 * i + k]);
    }
    size_t count = 0;
    const char* indices = accessor_data(primitive.at("indices"), kUnsignedInt,
                                        "SCALAR", 4, &count);
    Require<FormatError>(count % 3 == 0, name, ": ", count,
                         " indices is not a multiple of 3");
    mesh.faces.resize(count / 3);
    for (size_t f = 0; f < count / 3; ++f) {
      uint32_t tri[3];
      std::memcpy(tri, indices + f * 12, 12);
      for (int k = 0; k < 3; ++k) {
        Require<FormatError>(tri[k] < n, name, ": index ", tri[k],
                             " out of range (", n, " vertices)");
        mesh.faces[f][k] = static_cast<int>(tri[k]);
      }
    }
  } catch (const json::exception& e) {
    throw FormatError(StrCat(name, ": glTF JSON lacks a field: ", e.what()));
  }
  return mesh;
}

}  // namespace ento3d
