#include "core/mesh_topology.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <numeric>
#include <tuple>
#include <unordered_map>

#include "core/error.h"

namespace ento3d {
namespace {

uint64_t EdgeKey(int a, int b) {
  const uint32_t lo = static_cast<uint32_t>(std::min(a, b));
  const uint32_t hi = static_cast<uint32_t>(std::max(a, b));
  return (uint64_t(lo) << 32) | hi;
}

struct EdgeUse {
  int count = 0;
  int forward = 0;  // traversals from the lower to the higher index
  int first_face = -1;
};

// Union-find over faces, for components and vertex fans.
class DisjointSets {
 public:
  explicit DisjointSets(size_t n) : parent_(n) {
    std::iota(parent_.begin(), parent_.end(), 0);
  }
  size_t Find(size_t x) {
    while (parent_[x] != x) x = parent_[x] = parent_[parent_[x]];
    return x;
  }
  void Union(size_t a, size_t b) { parent_[Find(a)] = Find(b); }

 private:
  std::vector<size_t> parent_;
};

}  // namespace

std::string MeshTopology::Report() const {
  return StrCat(vertices, " vertices, ", faces, " faces, ", components,
                " component(s), ", border_edges, " border edges, ",
                non_manifold_edges, " non-manifold edges, ",
                non_manifold_vertices, " non-manifold vertices, ",
                inconsistent_edges, " inconsistently oriented edges, ",
                degenerate_faces, " degenerate faces");
}

std::vector<int> FirstVertexAtSamePosition(const TriangleMesh& mesh) {
  std::map<std::tuple<float, float, float>, int> first;
  std::vector<int> id(mesh.vertices.size());
  for (size_t v = 0; v < mesh.vertices.size(); ++v) {
    const Eigen::Vector3f& p = mesh.vertices[v];
    id[v] =
        first.emplace(std::make_tuple(p.x(), p.y(), p.z()), static_cast<int>(v))
            .first->second;
  }
  return id;
}

TriangleMesh WeldIdenticalVertices(const TriangleMesh& mesh) {
  TriangleMesh welded = mesh;
  const std::vector<int> id = FirstVertexAtSamePosition(mesh);
  for (Eigen::Vector3i& f : welded.faces) {
    for (int k = 0; k < 3; ++k) f[k] = id[f[k]];
  }
  RemoveUnusedVertices(&welded);
  return welded;
}

MeshTopology AnalyzeTopology(const TriangleMesh& input,
                             bool weld_identical_vertices) {
  Require(input.IsConsistent(), "mesh topology: a face index is out of range");
  TriangleMesh welded;
  if (weld_identical_vertices) welded = WeldIdenticalVertices(input);
  const TriangleMesh& mesh = weld_identical_vertices ? welded : input;
  MeshTopology t;
  t.vertices = mesh.vertices.size();
  t.faces = mesh.faces.size();
  std::unordered_map<uint64_t, EdgeUse> edges;
  edges.reserve(mesh.faces.size() * 2);
  DisjointSets components(mesh.faces.size());
  std::vector<char> used(mesh.vertices.size(), 0);
  for (size_t f = 0; f < mesh.faces.size(); ++f) {
    const Eigen::Vector3i& face = mesh.faces[f];
    if (face[0] == face[1] || face[1] == face[2] || face[2] == face[0]) {
      ++t.degenerate_faces;
      continue;
    }
    for (int k = 0; k < 3; ++k) {
      used[face[k]] = 1;
      const int a = face[k], b = face[(k + 1) % 3];
      EdgeUse& use = edges[EdgeKey(a, b)];
      ++use.count;
      if (a < b) ++use.forward;
      if (use.first_face >= 0) {
        components.Union(f, use.first_face);
      } else {
        use.first_face = static_cast<int>(f);
      }
    }
  }
  t.edges = edges.size();
  for (const auto& [key, use] : edges) {
    if (use.count == 1) ++t.border_edges;
    if (use.count > 2) ++t.non_manifold_edges;
    if (use.count == 2 && use.forward != 1) ++t.inconsistent_edges;
  }
  std::vector<char> is_root(mesh.faces.size(), 0);
  for (size_t f = 0; f < mesh.faces.size(); ++f) {
    const Eigen::Vector3i& face = mesh.faces[f];
    if (face[0] == face[1] || face[1] == face[2] || face[2] == face[0])
      continue;
    if (!is_root[components.Find(f)]) {
      is_root[components.Find(f)] = 1;
      ++t.components;
    }
  }
  t.unused_vertices =
      static_cast<size_t>(std::count(used.begin(), used.end(), 0));

  // Vertex fans: faces around a vertex joined when they share an edge at
  // it; more than one fan is a pinched (non-manifold) vertex.
  std::vector<std::vector<std::pair<int, int>>> corners(mesh.vertices.size());
  for (size_t f = 0; f < mesh.faces.size(); ++f) {
    const Eigen::Vector3i& face = mesh.faces[f];
    if (face[0] == face[1] || face[1] == face[2] || face[2] == face[0])
      continue;
    for (int k = 0; k < 3; ++k)
      corners[face[k]].push_back({static_cast<int>(f), k});
  }
  for (size_t v = 0; v < corners.size(); ++v) {
    const auto& around = corners[v];
    if (around.size() < 2) continue;
    // Each corner has two neighbour vertices; corners sharing one are in
    // the same fan.
    DisjointSets fans(around.size());
    std::unordered_map<int, size_t> by_neighbour;
    for (size_t c = 0; c < around.size(); ++c) {
      const Eigen::Vector3i& face = mesh.faces[around[c].first];
      const int k = around[c].second;
      for (const int n : {face[(k + 1) % 3], face[(k + 2) % 3]}) {
        const auto it = by_neighbour.find(n);
        if (it == by_neighbour.end()) {
          by_neighbour.emplace(n, c);
        } else {
          fans.Union(c, it->second);
        }
      }
    }
    const size_t root = fans.Find(0);
    for (size_t c = 1; c < around.size(); ++c) {
      if (fans.Find(c) != root) {
        ++t.non_manifold_vertices;
        break;
      }
    }
  }
  return t;
}

double SignedVolume(const TriangleMesh& mesh) {
  // Relative to the centroid of the vertices, for precision far from 0.
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3f& v : mesh.vertices) origin += v.cast<double>();
  if (!mesh.vertices.empty()) origin /= double(mesh.vertices.size());
  double volume = 0.0;
  for (const Eigen::Vector3i& f : mesh.faces) {
    const Eigen::Vector3d a = mesh.vertices[f[0]].cast<double>() - origin;
    const Eigen::Vector3d b = mesh.vertices[f[1]].cast<double>() - origin;
    const Eigen::Vector3d c = mesh.vertices[f[2]].cast<double>() - origin;
    volume += a.dot(b.cross(c));
  }
  return volume / 6.0;
}

std::vector<Eigen::Vector3f> ComputeVertexNormals(const TriangleMesh& mesh) {
  std::vector<Eigen::Vector3d> sum(mesh.vertices.size(),
                                   Eigen::Vector3d::Zero());
  for (const Eigen::Vector3i& f : mesh.faces) {
    const Eigen::Vector3d a = mesh.vertices[f[0]].cast<double>();
    const Eigen::Vector3d n =
        (mesh.vertices[f[1]].cast<double>() - a)
            .cross(mesh.vertices[f[2]].cast<double>() - a);
    for (int k = 0; k < 3; ++k) sum[f[k]] += n;  // length = 2 * area
  }
  std::vector<Eigen::Vector3f> normals(sum.size(), Eigen::Vector3f::Zero());
  for (size_t i = 0; i < sum.size(); ++i) {
    const double length = sum[i].norm();
    if (length > 0.0) normals[i] = (sum[i] / length).cast<float>();
  }
  return normals;
}

void RemoveUnusedVertices(TriangleMesh* mesh) {
  std::vector<int> index(mesh->vertices.size(), -1);
  for (const Eigen::Vector3i& f : mesh->faces)
    for (int k = 0; k < 3; ++k) index[f[k]] = 0;
  TriangleMesh out;
  for (size_t i = 0; i < index.size(); ++i) {
    if (index[i] < 0) continue;
    index[i] = static_cast<int>(out.vertices.size());
    out.vertices.push_back(mesh->vertices[i]);
    if (!mesh->normals.empty()) out.normals.push_back(mesh->normals[i]);
    if (!mesh->colors.empty()) out.colors.push_back(mesh->colors[i]);
  }
  out.faces.reserve(mesh->faces.size());
  for (const Eigen::Vector3i& f : mesh->faces)
    out.faces.emplace_back(index[f[0]], index[f[1]], index[f[2]]);
  out.face_labels = std::move(mesh->face_labels);
  *mesh = std::move(out);
}

void RequireValidMesh(const TriangleMesh& mesh, const std::string& source) {
  Require(mesh.IsConsistent(), source,
          ": a face index is out of range or a vertex/face attribute has the "
          "wrong length (",
          mesh.vertices.size(), " vertices, ", mesh.faces.size(), " faces)");
  for (size_t i = 0; i < mesh.vertices.size(); ++i) {
    Require(mesh.vertices[i].allFinite(), source, ": vertex ", i,
            " has a non-finite coordinate (NaN or infinity); remove it");
  }
}

}  // namespace ento3d
