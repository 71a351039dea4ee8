#include "mesh/mesh_export.h"

#include <Eigen/Geometry>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <tuple>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/mesh_topology.h"
#include "core/ply_io.h"
#include "mesh/glb_io.h"

namespace fs = std::filesystem;

namespace ento3d {
namespace {

void Append(std::string* out, const void* data, size_t size) {
  out->append(static_cast<const char*>(data), size);
}

// Parses an OBJ face corner ("7", "7/2", "7//3", "-1/..."), 0-based.
int ObjIndex(const std::string& token, size_t vertex_count,
             const fs::path& path, int line) {
  const std::string number = token.substr(0, token.find('/'));
  long value = 0;
  try {
    size_t used = 0;
    value = std::stol(number, &used);
    if (used != number.size()) throw std::invalid_argument(number);
  } catch (const std::exception&) {
    throw FormatError(StrCat(path.string(), ":", line, ": face index '", token,
                             "' is not a number"));
  }
  const long index = value < 0 ? long(vertex_count) + value : value - 1;
  Require<FormatError>(index >= 0 && index < long(vertex_count), path.string(),
                       ":", line, ": face index ", value, " is out of range (",
                       vertex_count, " vertices so far)");
  return static_cast<int>(index);
}

}  // namespace

void WriteObjMesh(const fs::path& path, const TriangleMesh& mesh) {
  RequireValidMesh(mesh, path.string());
  fs::path mtl = path;
  mtl.replace_extension(".mtl");
  WriteFileAtomically(mtl,
                      "# ento3d mesh material; colours are per vertex (v x y z "
                      "r g b)\nnewmtl specimen\nKa 1 1 1\nKd 1 1 1\nKs 0 0 0\n"
                      "illum 1\n");
  std::ostringstream out;
  out.precision(9);
  out << "# ento3d mesh, units: millimetres\n# " << mesh.vertices.size()
      << " vertices, " << mesh.faces.size() << " faces\nmtllib "
      << mtl.filename().string() << "\n";
  const bool colors = mesh.colors.size() == mesh.vertices.size();
  for (size_t i = 0; i < mesh.vertices.size(); ++i) {
    const Eigen::Vector3f& v = mesh.vertices[i];
    out << "v " << v.x() << ' ' << v.y() << ' ' << v.z();
    if (colors) {
      out.precision(4);
      out << ' ' << mesh.colors[i][0] / 255.0 << ' '
          << mesh.colors[i][1] / 255.0 << ' ' << mesh.colors[i][2] / 255.0;
      out.precision(9);
    }
    out << '\n';
  }
  const bool normals = mesh.normals.size() == mesh.vertices.size();
  if (normals) {
    out.precision(6);
    for (const Eigen::Vector3f& n : mesh.normals)
      out << "vn " << n.x() << ' ' << n.y() << ' ' << n.z() << '\n';
  }
  out << "usemtl specimen\n";
  for (const Eigen::Vector3i& f : mesh.faces) {
    out << 'f';
    for (int k = 0; k < 3; ++k) {
      out << ' ' << f[k] + 1;
      if (normals) out << "//" << f[k] + 1;
    }
    out << '\n';
  }
  WriteFileAtomically(path, out.str());
}

TriangleMesh ReadObjMesh(const fs::path& path) {
  RequireRegularFile(path);
  std::istringstream in(ReadFileToString(path));
  TriangleMesh mesh;
  std::vector<Eigen::Vector3f> normals;
  std::string line;
  int line_number = 0;
  bool any_color = false;
  while (std::getline(in, line)) {
    ++line_number;
    std::istringstream fields(line);
    std::string tag;
    if (!(fields >> tag) || tag[0] == '#') continue;
    if (tag == "v") {
      Eigen::Vector3f v;
      Require<FormatError>(bool(fields >> v.x() >> v.y() >> v.z()),
                           path.string(), ":", line_number,
                           ": a vertex needs three coordinates");
      mesh.vertices.push_back(v);
      Eigen::Vector3f c;
      if (fields >> c.x() >> c.y() >> c.z()) {
        any_color = true;
        mesh.colors.push_back((c.cwiseMax(0.0f).cwiseMin(1.0f) * 255.0f)
                                  .array()
                                  .round()
                                  .cast<uint8_t>());
      } else {
        mesh.colors.push_back(Vector3ub(255, 255, 255));
      }
    } else if (tag == "vn") {
      Eigen::Vector3f n;
      Require<FormatError>(bool(fields >> n.x() >> n.y() >> n.z()),
                           path.string(), ":", line_number,
                           ": a normal needs three components");
      normals.push_back(n);
    } else if (tag == "f") {
      std::vector<int> corners;
      std::string token;
      while (fields >> token)
        corners.push_back(
            ObjIndex(token, mesh.vertices.size(), path, line_number));
      Require<FormatError>(corners.size() >= 3, path.string(), ":", line_number,
                           ": a face needs three vertices");
      for (size_t k = 1; k + 1 < corners.size(); ++k)
        mesh.faces.emplace_back(corners[0], corners[k], corners[k + 1]);
    }
  }
  if (!any_color) mesh.colors.clear();
  // Normals are kept when there is one per vertex (as WriteObjMesh writes).
  if (normals.size() == mesh.vertices.size()) mesh.normals = normals;
  return mesh;
}

void WriteStlMesh(const fs::path& path, const TriangleMesh& mesh) {
  RequireValidMesh(mesh, path.string());
  std::string out;
  out.reserve(84 + mesh.faces.size() * 50);
  char header[80] = {};
  std::snprintf(header, sizeof(header), "ento3d mesh, units: millimetres");
  Append(&out, header, 80);
  const uint32_t count = static_cast<uint32_t>(mesh.faces.size());
  Append(&out, &count, 4);
  for (const Eigen::Vector3i& f : mesh.faces) {
    const Eigen::Vector3f& a = mesh.vertices[f[0]];
    const Eigen::Vector3f& b = mesh.vertices[f[1]];
    const Eigen::Vector3f& c = mesh.vertices[f[2]];
    const Eigen::Vector3f n = (b - a).cross(c - a).normalized();
    const float values[12] = {n.x(), n.y(), n.z(), a.x(), a.y(), a.z(),
                              b.x(), b.y(), b.z(), c.x(), c.y(), c.z()};
    Append(&out, values, sizeof(values));
    const uint16_t attributes = 0;
    Append(&out, &attributes, 2);
  }
  WriteFileAtomically(path, out);
}

TriangleMesh ReadStlMesh(const fs::path& path) {
  RequireRegularFile(path);
  const std::string data = ReadFileToString(path);
  Require<FormatError>(data.size() >= 84, path.string(), ": ", data.size(),
                       " bytes is too short for binary STL (ASCII STL is not "
                       "read)");
  uint32_t count = 0;
  std::memcpy(&count, data.data() + 80, 4);
  Require<FormatError>(data.size() == 84 + size_t(count) * 50, path.string(),
                       ": header says ", count, " triangles (",
                       84 + size_t(count) * 50, " bytes) but the file has ",
                       data.size(), " bytes (truncated, or ASCII STL)");
  TriangleMesh mesh;
  std::map<std::tuple<float, float, float>, int> index;
  for (uint32_t t = 0; t < count; ++t) {
    float values[12];
    std::memcpy(values, data.data() + 84 + size_t(t) * 50, sizeof(values));
    Eigen::Vector3i face;
    for (int k = 0; k < 3; ++k) {
      const auto key = std::make_tuple(values[3 + 3 * k], values[4 + 3 * k],
                                       values[5 + 3 * k]);
      const auto [it, added] =
          index.emplace(key, static_cast<int>(mesh.vertices.size()));
      if (added)
        mesh.vertices.emplace_back(std::get<0>(key), std::get<1>(key),
                                   std::get<2>(key));
      face[k] = it->second;
    }
    mesh.faces.push_back(face);
  }
  return mesh;
}

TriangleMesh ReadMeshFile(const fs::path& path) {
  std::string ext = path.extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(c));
  if (ext == ".ply") return ReadPlyMesh(path);
  if (ext == ".obj") return ReadObjMesh(path);
  if (ext == ".stl") return ReadStlMesh(path);
  if (ext == ".glb") return ReadGlb(path);
  throw FormatError(StrCat(path.string(), ": unknown mesh extension '", ext,
                           "' (use .ply, .obj, .stl or .glb)"));
}

}  // namespace ento3d
