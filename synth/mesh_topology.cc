#include "synth/mesh_topology.h"

#include <algorithm>
#include <cstdint>
#include <map>
#include <numeric>
#include <tuple>
#include <unordered_map>
#include <vector>

#include <Eigen/Geometry>

#include "core/error.h"

namespace ento3d {
namespace {

// Maps every vertex to the first vertex at the same position.
std::vector<int> MergedIds(const TriangleMesh& mesh, bool merge) {
  std::vector<int> ids(mesh.vertices.size());
  std::iota(ids.begin(), ids.end(), 0);
  if (!merge) return ids;
  std::map<std::tuple<float, float, float>, int> first;
  for (size_t v = 0; v < mesh.vertices.size(); ++v) {
    const Eigen::Vector3f& p = mesh.vertices[v];
    ids[v] =
        first.emplace(std::make_tuple(p.x(), p.y(), p.z()), static_cast<int>(v))
            .first->second;
  }
  return ids;
}

int Find(std::vector<int>* parent, int x) {
  while ((*parent)[x] != x) {
    (*parent)[x] = (*parent)[(*parent)[x]];
    x = (*parent)[x];
  }
  return x;
}

}  // namespace

MeshTopology AnalyzeTopology(const TriangleMesh& mesh,
                             bool merge_duplicate_vertices) {
  Require(mesh.IsConsistent(), "mesh topology: a face index is out of range");
  MeshTopology topology;
  topology.num_faces = mesh.faces.size();
  const std::vector<int> ids = MergedIds(mesh, merge_duplicate_vertices);
  // Per undirected edge: uses in each direction (low->high, high->low).
  struct EdgeUse {
    int forward = 0, backward = 0;
  };
  std::unordered_map<uint64_t, EdgeUse> edges;
  edges.reserve(mesh.faces.size() * 2);
  std::vector<int> parent(mesh.faces.size());
  std::iota(parent.begin(), parent.end(), 0);
  std::unordered_map<uint64_t, int> edge_face;  // an earlier face per edge
  std::vector<char> used_vertex(mesh.vertices.size(), 0);
  size_t live_faces = 0;
  for (size_t f = 0; f < mesh.faces.size(); ++f) {
    const int v[3] = {ids[mesh.faces[f][0]], ids[mesh.faces[f][1]],
                      ids[mesh.faces[f][2]]};
    if (v[0] == v[1] || v[1] == v[2] || v[2] == v[0]) {
      ++topology.degenerate_faces;
      continue;
    }
    ++live_faces;
    const Eigen::Vector3d a = mesh.vertices[v[0]].cast<double>();
    const Eigen::Vector3d b = mesh.vertices[v[1]].cast<double>();
    const Eigen::Vector3d c = mesh.vertices[v[2]].cast<double>();
    topology.area_mm2 += 0.5 * (b - a).cross(c - a).norm();
    topology.signed_volume_mm3 += a.dot(b.cross(c)) / 6.0;
    for (int k = 0; k < 3; ++k) {
      used_vertex[v[k]] = 1;
      const int from = v[k], to = v[(k + 1) % 3];
      const uint64_t key = static_cast<uint64_t>(std::min(from, to)) << 32 |
                           static_cast<uint32_t>(std::max(from, to));
      EdgeUse& use = edges[key];
      (from < to ? use.forward : use.backward) += 1;
      const auto [it, inserted] = edge_face.emplace(key, static_cast<int>(f));
      if (!inserted) {
        parent[Find(&parent, static_cast<int>(f))] = Find(&parent, it->second);
      }
    }
  }
  topology.num_vertices = std::count(used_vertex.begin(), used_vertex.end(), 1);
  topology.num_edges = edges.size();
  for (const auto& [key, use] : edges) {
    const int total = use.forward + use.backward;
    if (total == 1) ++topology.boundary_edges;
    if (total > 2) ++topology.nonmanifold_edges;
    if (total == 2 && use.forward != 1) ++topology.inconsistent_edges;
  }
  for (size_t f = 0; f < mesh.faces.size(); ++f) {
    const Eigen::Vector3i& face = mesh.faces[f];
    const bool degenerate = ids[face[0]] == ids[face[1]] ||
                            ids[face[1]] == ids[face[2]] ||
                            ids[face[2]] == ids[face[0]];
    if (!degenerate &&
        Find(&parent, static_cast<int>(f)) == static_cast<int>(f)) {
      ++topology.components;
    }
  }
  topology.watertight = live_faces > 0 && topology.boundary_edges == 0 &&
                        topology.nonmanifold_edges == 0 &&
                        topology.inconsistent_edges == 0;
  return topology;
}

}  // namespace ento3d
