#include "core/ply_io.h"

#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

#include "core/atomic_file.h"
#include "core/error.h"

namespace fs = std::filesystem;

namespace ento3d {
namespace {

enum class PlyType {
  kInt8,
  kUInt8,
  kInt16,
  kUInt16,
  kInt32,
  kUInt32,
  kFloat32,
  kFloat64
};

struct PlyProperty {
  std::string name;
  PlyType type = PlyType::kFloat32;
  bool is_list = false;
  PlyType count_type = PlyType::kUInt8;
};

struct PlyElement {
  std::string name;
  size_t count = 0;
  std::vector<PlyProperty> properties;
  int Find(const std::string& name) const {
    for (size_t i = 0; i < properties.size(); ++i) {
      if (properties[i].name == name) return static_cast<int>(i);
    }
    return -1;
  }
};

struct PlyHeader {
  bool ascii = false;
  bool big_endian = false;
  std::vector<PlyElement> elements;
};

bool ParseType(const std::string& name, PlyType* type) {
  static const std::pair<const char*, PlyType> kTypes[] = {
      {"char", PlyType::kInt8},      {"int8", PlyType::kInt8},
      {"uchar", PlyType::kUInt8},    {"uint8", PlyType::kUInt8},
      {"short", PlyType::kInt16},    {"int16", PlyType::kInt16},
      {"ushort", PlyType::kUInt16},  {"uint16", PlyType::kUInt16},
      {"int", PlyType::kInt32},      {"int32", PlyType::kInt32},
      {"uint", PlyType::kUInt32},    {"uint32", PlyType::kUInt32},
      {"float", PlyType::kFloat32},  {"float32", PlyType::kFloat32},
      {"double", PlyType::kFloat64}, {"float64", PlyType::kFloat64}};
  for (const auto& [n, t] : kTypes) {
    if (name == n) {
      *type = t;
      return true;
    }
  }
  return false;
}

size_t TypeSize(PlyType type) {
  switch (type) {
    case PlyType::kInt8:
    case PlyType::kUInt8:
      return 1;
    case PlyType::kInt16:
    case PlyType::kUInt16:
      return 2;
    case PlyType::kInt32:
    case PlyType::kUInt32:
    case PlyType::kFloat32:
      return 4;
    case PlyType::kFloat64:
      return 8;
  }
  return 0;
}

PlyHeader ParseHeader(std::istream& in, const std::string& file) {
  PlyHeader header;
  std::string line;
  auto fail = [&](const std::string& what) {
    throw FormatError(StrCat(file, ": not a valid PLY file: ", what));
  };
  if (!std::getline(in, line) || line.substr(0, 3) != "ply")
    fail("missing 'ply' magic");
  bool has_format = false;
  while (true) {
    if (!std::getline(in, line)) fail("header ends before 'end_header'");
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream words(line);
    std::string keyword;
    words >> keyword;
    if (keyword.empty() || keyword == "comment" || keyword == "obj_info")
      continue;
    if (keyword == "end_header") break;
    if (keyword == "format") {
      std::string format;
      words >> format;
      if (format == "ascii")
        header.ascii = true;
      else if (format == "binary_big_endian")
        header.big_endian = true;
      else if (format != "binary_little_endian")
        fail("unknown format '" + format + "'");
      has_format = true;
    } else if (keyword == "element") {
      PlyElement element;
      long long count = -1;
      words >> element.name >> count;
      if (element.name.empty() || count < 0)
        fail("bad element line '" + line + "'");
      element.count = static_cast<size_t>(count);
      header.elements.push_back(element);
    } else if (keyword == "property") {
      if (header.elements.empty()) fail("property before any element");
      PlyProperty property;
      std::string type;
      words >> type;
      if (type == "list") {
        std::string count_type, item_type;
        words >> count_type >> item_type >> property.name;
        property.is_list = true;
        if (!ParseType(count_type, &property.count_type) ||
            !ParseType(item_type, &property.type)) {
          fail("bad list property '" + line + "'");
        }
      } else {
        words >> property.name;
        if (!ParseType(type, &property.type))
          fail("unknown property type '" + type + "'");
      }
      if (property.name.empty()) fail("property without a name");
      header.elements.back().properties.push_back(property);
    } else {
      fail("unexpected header line '" + line + "'");
    }
  }
  if (!has_format) fail("no format line");
  return header;
}

// Reads values from the body, ASCII or binary, with bounds checks so that a
// short file is an error and not a crash.
class BodyReader {
 public:
  BodyReader(std::istream& in, const PlyHeader& header, std::string file)
      : in_(in),
        ascii_(header.ascii),
        swap_(header.big_endian),
        file_(std::move(file)) {}

  double Read(PlyType type, const std::string& where) {
    if (ascii_) {
      // Read a token and parse it with strtod, which (unlike operator>>)
      // accepts "nan" and "inf" as other programs write them.
      std::string token;
      if (!(in_ >> token)) Short(where);
      char* end = nullptr;
      const double value = std::strtod(token.c_str(), &end);
      if (end == token.c_str() || *end != '\0') {
        throw FormatError(
            StrCat(file_, ": '", token, "' is not a number, at ", where));
      }
      return value;
    }
    unsigned char bytes[8];
    const size_t size = TypeSize(type);
    if (!in_.read(reinterpret_cast<char*>(bytes), size)) Short(where);
    if (swap_) std::reverse(bytes, bytes + size);
    switch (type) {
      case PlyType::kInt8:
        return static_cast<int8_t>(bytes[0]);
      case PlyType::kUInt8:
        return bytes[0];
      case PlyType::kInt16: {
        int16_t v;
        std::memcpy(&v, bytes, 2);
        return v;
      }
      case PlyType::kUInt16: {
        uint16_t v;
        std::memcpy(&v, bytes, 2);
        return v;
      }
      case PlyType::kInt32: {
        int32_t v;
        std::memcpy(&v, bytes, 4);
        return v;
      }
      case PlyType::kUInt32: {
        uint32_t v;
        std::memcpy(&v, bytes, 4);
        return v;
      }
      case PlyType::kFloat32: {
        float v;
        std::memcpy(&v, bytes, 4);
        return v;
      }
      case PlyType::kFloat64: {
        double v;
        std::memcpy(&v, bytes, 8);
        return v;
      }
    }
    return 0.0;
  }

  [[noreturn]] void Short(const std::string& where) {
    throw FormatError(StrCat(file_, ": body ends early, at ", where,
                             " (truncated or wrong header counts)"));
  }

 private:
  std::istream& in_;
  bool ascii_;
  bool swap_;
  std::string file_;
};

// What a reader wants from each vertex and face.
struct PlyData {
  std::vector<Eigen::Vector3f> points, normals;
  std::vector<Vector3ub> colors;
  std::vector<int32_t> vertex_labels;
  std::vector<Eigen::Vector3i> faces;
  std::vector<int32_t> face_labels;
};

int FindAny(const PlyElement& e, std::initializer_list<const char*> names) {
  for (const char* name : names) {
    const int i = e.Find(name);
    if (i >= 0) return i;
  }
  return -1;
}

void ReadVertices(const PlyElement& e, BodyReader& body, PlyData* data,
                  const std::string& file) {
  const int x = e.Find("x"), y = e.Find("y"), z = e.Find("z");
  if (x < 0 || y < 0 || z < 0) {
    throw FormatError(
        StrCat(file, ": vertex element has no x, y, z properties"));
  }
  const int nx = e.Find("nx"), ny = e.Find("ny"), nz = e.Find("nz");
  const int r = FindAny(e, {"red", "diffuse_red", "r"});
  const int g = FindAny(e, {"green", "diffuse_green", "g"});
  const int b = FindAny(e, {"blue", "diffuse_blue", "b"});
  const int label = e.Find("label");
  const bool has_normals = nx >= 0 && ny >= 0 && nz >= 0;
  const bool has_colors = r >= 0 && g >= 0 && b >= 0;
  data->points.resize(e.count);
  if (has_normals) data->normals.resize(e.count);
  if (has_colors) data->colors.resize(e.count);
  if (label >= 0) data->vertex_labels.resize(e.count);
  std::vector<double> row(e.properties.size());
  for (size_t i = 0; i < e.count; ++i) {
    for (size_t p = 0; p < e.properties.size(); ++p) {
      const PlyProperty& prop = e.properties[p];
      if (prop.is_list) {
        const std::string where = StrCat("vertex ", i, " of ", e.count);
        const double n = body.Read(prop.count_type, where);
        for (long k = 0; k < static_cast<long>(n); ++k)
          body.Read(prop.type, where);
        row[p] = 0;
      } else {
        row[p] = body.Read(prop.type, StrCat("vertex ", i, " of ", e.count));
      }
    }
    data->points[i] = Eigen::Vector3f(row[x], row[y], row[z]);
    if (has_normals)
      data->normals[i] = Eigen::Vector3f(row[nx], row[ny], row[nz]);
    if (has_colors) data->colors[i] = Vector3ub(row[r], row[g], row[b]);
    if (label >= 0) data->vertex_labels[i] = static_cast<int32_t>(row[label]);
  }
}

void ReadFaces(const PlyElement& e, BodyReader& body, PlyData* data,
               const std::string& file) {
  const int indices = FindAny(e, {"vertex_indices", "vertex_index"});
  if (indices < 0 || !e.properties[indices].is_list) {
    throw FormatError(
        StrCat(file, ": face element has no vertex_indices list"));
  }
  const int label = e.Find("label");
  std::vector<int> polygon;
  for (size_t i = 0; i < e.count; ++i) {
    const std::string where = StrCat("face ", i, " of ", e.count);
    double face_label = 0;
    for (size_t p = 0; p < e.properties.size(); ++p) {
      const PlyProperty& prop = e.properties[p];
      if (!prop.is_list) {
        const double v = body.Read(prop.type, where);
        if (static_cast<int>(p) == label) face_label = v;
        continue;
      }
      const double n = body.Read(prop.count_type, where);
      if (n < 0 || n > 1e6) body.Short(where);
      const bool keep = static_cast<int>(p) == indices;
      if (keep) polygon.resize(static_cast<size_t>(n));
      for (size_t k = 0; k < static_cast<size_t>(n); ++k) {
        const double v = body.Read(prop.type, where);
        if (keep) polygon[k] = static_cast<int>(v);
      }
    }
    if (polygon.size() < 3) {
      throw FormatError(StrCat(file, ": ", where, " has ", polygon.size(),
                               " vertices; a face needs at least 3"));
    }
    for (int idx : polygon) {
      if (idx < 0 || static_cast<size_t>(idx) >= data->points.size()) {
        throw FormatError(StrCat(file, ": ", where, " refers to vertex ", idx,
                                 " but there are ", data->points.size()));
      }
    }
    // Polygons with more than three corners are fanned into triangles.
    for (size_t k = 1; k + 1 < polygon.size(); ++k) {
      data->faces.emplace_back(polygon[0], polygon[k], polygon[k + 1]);
      if (label >= 0)
        data->face_labels.push_back(static_cast<int32_t>(face_label));
    }
  }
}

void SkipElement(const PlyElement& e, BodyReader& body) {
  for (size_t i = 0; i < e.count; ++i) {
    const std::string where = StrCat(e.name, " ", i, " of ", e.count);
    for (const PlyProperty& prop : e.properties) {
      if (prop.is_list) {
        const double n = body.Read(prop.count_type, where);
        for (long k = 0; k < static_cast<long>(n); ++k)
          body.Read(prop.type, where);
      } else {
        body.Read(prop.type, where);
      }
    }
  }
}

PlyData ReadPly(const fs::path& path) {
  const std::string file = path.string();
  RequireRegularFile(path);
  std::ifstream in(path, std::ios::binary);
  Require<FileError>(static_cast<bool>(in), file, ": cannot open for reading");
  const PlyHeader header = ParseHeader(in, file);
  BodyReader body(in, header, file);
  PlyData data;
  bool has_vertices = false;
  for (const PlyElement& e : header.elements) {
    if (e.name == "vertex") {
      ReadVertices(e, body, &data, file);
      has_vertices = true;
    } else if (e.name == "face") {
      ReadFaces(e, body, &data, file);
    } else {
      SkipElement(e, body);
    }
  }
  Require<FormatError>(has_vertices, file, ": no vertex element");
  return data;
}

// Writes one value of a fixed type, binary little-endian or ASCII.
class BodyWriter {
 public:
  BodyWriter(std::ostream& out, bool ascii) : out_(out), ascii_(ascii) {}
  template <typename T>
  void Put(T value) {
    if (ascii_) {
      if (std::is_floating_point<T>::value) {
        out_ << static_cast<double>(value) << ' ';
      } else {
        out_ << static_cast<long long>(value) << ' ';
      }
    } else {
      out_.write(reinterpret_cast<const char*>(&value), sizeof(T));
    }
  }
  void EndRow() {
    if (ascii_) out_ << '\n';
  }

 private:
  std::ostream& out_;
  bool ascii_;
};

void WriteVertexHeader(std::ostream& out, size_t count, bool normals,
                       bool colors, bool labels) {
  out << "element vertex " << count << "\n"
      << "property float x\nproperty float y\nproperty float z\n";
  if (normals)
    out << "property float nx\nproperty float ny\nproperty float nz\n";
  if (colors)
    out << "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  if (labels) out << "property int label\n";
}

void WriteVertices(BodyWriter& w, const std::vector<Eigen::Vector3f>& points,
                   const std::vector<Eigen::Vector3f>& normals,
                   const std::vector<Vector3ub>& colors,
                   const std::vector<int32_t>& labels) {
  for (size_t i = 0; i < points.size(); ++i) {
    for (int k = 0; k < 3; ++k) w.Put<float>(points[i][k]);
    if (!normals.empty())
      for (int k = 0; k < 3; ++k) w.Put<float>(normals[i][k]);
    if (!colors.empty())
      for (int k = 0; k < 3; ++k) w.Put<uint8_t>(colors[i][k]);
    if (!labels.empty()) w.Put<int32_t>(labels[i]);
    w.EndRow();
  }
}

void WritePly(const fs::path& path, PlyFormat format,
              const std::function<void(std::ostream&, BodyWriter&)>&
                  write_header_and_body) {
  WriteAtomically(path, [&](const fs::path& temporary) {
    std::ofstream out(temporary, std::ios::binary);
    Require<FileError>(static_cast<bool>(out), temporary.string(),
                       ": cannot open for writing");
    out.precision(9);
    out << "ply\nformat "
        << (format == PlyFormat::kAscii ? "ascii" : "binary_little_endian")
        << " 1.0\ncomment written by ento3d (units: millimetres)\n";
    BodyWriter writer(out, format == PlyFormat::kAscii);
    write_header_and_body(out, writer);
    out.close();
    Require<FileError>(!out.fail(), temporary.string(),
                       ": write failed (disk full?)");
  });
}

}  // namespace

PointCloud ReadPlyPointCloud(const fs::path& path) {
  PlyData data = ReadPly(path);
  PointCloud cloud;
  cloud.points = std::move(data.points);
  cloud.normals = std::move(data.normals);
  cloud.colors = std::move(data.colors);
  cloud.labels = std::move(data.vertex_labels);
  return cloud;
}

TriangleMesh ReadPlyMesh(const fs::path& path) {
  PlyData data = ReadPly(path);
  TriangleMesh mesh;
  mesh.vertices = std::move(data.points);
  mesh.normals = std::move(data.normals);
  mesh.colors = std::move(data.colors);
  mesh.faces = std::move(data.faces);
  mesh.face_labels = std::move(data.face_labels);
  return mesh;
}

void WritePlyPointCloud(const fs::path& path, const PointCloud& cloud,
                        PlyFormat format) {
  Require(cloud.IsConsistent(), path.string(),
          ": point cloud attributes do not match the point count");
  WritePly(path, format, [&](std::ostream& out, BodyWriter& w) {
    WriteVertexHeader(out, cloud.size(), cloud.HasNormals(), cloud.HasColors(),
                      cloud.HasLabels());
    out << "end_header\n";
    WriteVertices(w, cloud.points, cloud.normals, cloud.colors, cloud.labels);
  });
}

void WritePlyMesh(const fs::path& path, const TriangleMesh& mesh,
                  PlyFormat format) {
  Require(mesh.IsConsistent(), path.string(),
          ": mesh attributes or face indices are inconsistent");
  WritePly(path, format, [&](std::ostream& out, BodyWriter& w) {
    WriteVertexHeader(out, mesh.vertices.size(), !mesh.normals.empty(),
                      !mesh.colors.empty(), false);
    out << "element face " << mesh.faces.size() << "\n"
        << "property list uchar int vertex_indices\n";
    if (!mesh.face_labels.empty()) out << "property int label\n";
    out << "end_header\n";
    WriteVertices(w, mesh.vertices, mesh.normals, mesh.colors, {});
    for (size_t i = 0; i < mesh.faces.size(); ++i) {
      w.Put<uint8_t>(3);
      for (int k = 0; k < 3; ++k) w.Put<int32_t>(mesh.faces[i][k]);
      if (!mesh.face_labels.empty()) w.Put<int32_t>(mesh.face_labels[i]);
      w.EndRow();
    }
  });
}

}  // namespace ento3d
