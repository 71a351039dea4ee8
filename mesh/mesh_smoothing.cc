// Taubin smoothing over the mesh's distinct vertex positions.
#include "mesh/mesh_smoothing.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <vector>

#include "core/error.h"
#include "core/mesh_topology.h"

namespace ento3d {
void DescribeOptions(OptionSet<MeshSmoothingOptions>* set) {
  using O = MeshSmoothingOptions;
  set->Add("mesh-smooth", &O::iterations,
           "Taubin smoothing of the repaired mesh: iterations, each a "
           "shrinking and an inflating step (0: off)")
      .AtLeast(0);
  set->Add("mesh-smooth-lambda", &O::lambda,
           "Taubin smoothing: weight of the shrinking step")
      .Above(0)
      .Below(1);
  set->Add("mesh-smooth-mu", &O::mu,
           "Taubin smoothing: weight of the inflating step (negative, larger "
           "in size than mesh-smooth-lambda)")
      .Above(-1)
      .Below(0);
}

bool MeshSmoothingOptions::Check(std::string* error) const {
  if (!CheckDeclaredRanges(*this, error)) return false;
  if (!(-mu > lambda)) {
    *error = StrCat("mesh-smooth-lambda = ", lambda, ", mesh-smooth-mu = ", mu,
                    ": need mesh-smooth-lambda < -mesh-smooth-mu");
    return false;
  }
  return true;
}

std::string MeshSmoothingSummary::Report() const {
  if (iterations == 0) return "smoothing: off";
  return StrCat("smoothing: ", iterations, " Taubin iterations over ", vertices,
                " vertices; area ", area_before_mm2, " -> ", area_after_mm2,
                " mm^2 (", seconds, " s)");
}

void SmoothMesh(const MeshSmoothingOptions& options, TriangleMesh* mesh,
                MeshSmoothingSummary* summary) {
  const auto start = std::chrono::steady_clock::now();
  std::string error;
  Require<OptionError>(options.Check(&error), error);
  *summary = MeshSmoothingSummary();
  summary->area_before_mm2 = summary->area_after_mm2 = mesh->SurfaceArea();
  if (options.iterations == 0 || mesh->faces.empty()) return;

  // Distinct positions and, per vertex, its position's index.
  const std::vector<int> first_at = FirstVertexAtSamePosition(*mesh);
  std::vector<int> node(mesh->vertices.size());
  std::vector<Eigen::Vector3f> position;
  for (size_t v = 0; v < mesh->vertices.size(); ++v) {
    if (first_at[v] == static_cast<int>(v)) {
      node[v] = static_cast<int>(position.size());
      position.push_back(mesh->vertices[v]);
    } else {
      node[v] = node[first_at[v]];
    }
  }
  // Neighbours of each position, as a compressed adjacency list.
  std::vector<std::pair<int, int>> edges;
  edges.reserve(mesh->faces.size() * 6);
  for (const Eigen::Vector3i& f : mesh->faces)
    for (int k = 0; k < 3; ++k) {
      const int a = node[f[k]], b = node[f[(k + 1) % 3]];
      if (a == b) continue;
      edges.emplace_back(a, b);
      edges.emplace_back(b, a);
    }
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  std::vector<int> first(position.size() + 1, 0);
  for (const auto& [a, b] : edges) ++first[a + 1];
  for (size_t i = 0; i < position.size(); ++i) first[i + 1] += first[i];

  std::vector<Eigen::Vector3f> next(position.size());
  for (int step = 0; step < 2 * options.iterations; ++step) {
    const float weight =
        static_cast<float>(step % 2 == 0 ? options.lambda : options.mu);
#pragma omp parallel for schedule(static)
    for (long i = 0; i < static_cast<long>(position.size()); ++i) {
      const int begin = first[i], end = first[i + 1];
      if (begin == end) {
        next[i] = position[i];
        continue;
      }
      Eigen::Vector3f sum = Eigen::Vector3f::Zero();
      for (int e = begin; e < end; ++e) sum += position[edges[e].second];
      next[i] = position[i] + weight * (sum / float(end - begin) - position[i]);
    }
    position.swap(next);
  }
  for (size_t v = 0; v < mesh->vertices.size(); ++v)
    mesh->vertices[v] = position[node[v]];
  mesh->normals.clear();
  summary->iterations = options.iterations;
  summary->vertices = position.size();
  summary->area_after_mm2 = mesh->SurfaceArea();
  summary->seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
          .count();
}

}  // namespace ento3d
