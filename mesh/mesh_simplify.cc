// Edge-collapse decimation with Garland-Heckbert plane quadrics (CGAL).
#include "mesh/mesh_simplify.h"

#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/GarlandHeckbert_plane_policies.h>
#include <CGAL/Surface_mesh_simplification/edge_collapse.h>

#include <chrono>
#include <cmath>

#include "core/error.h"
#include "core/mesh_topology.h"
#include "core/progress.h"
#include "mesh/internal/cgal_mesh.h"

namespace ento3d {
namespace {

namespace SMS = CGAL::Surface_mesh_simplification;
using internal::Kernel;
using internal::SurfaceMesh;

// Stops at the face target (as an edge count: collapses remove edges) or
// when the cheapest collapse costs more than the squared error bound.
struct StopPredicate {
  size_t min_edges = 0;
  double max_cost = 0.0;  // 0: no bound

  template <typename FT, typename Profile>
  bool operator()(const FT& cost, const Profile& /*profile*/,
                  std::size_t /*initial_edges*/,
                  std::size_t current_edges) const {
    if (current_edges <= min_edges) return true;
    return max_cost > 0.0 && CGAL::to_double(cost) > max_cost;
  }
};

}  // namespace

void DescribeOptions(OptionSet<MeshSimplifyOptions>* set) {
  using O = MeshSimplifyOptions;
  set->Add("target-faces", &O::target_faces,
           "Decimate the mesh to at most this many faces (0: keep)");
  set->Add("max-error", &O::max_error_mm,
           "Decimate while the error stays below this many mm (0: no "
           "decimation by error)")
      .AtLeast(0);
}

bool MeshSimplifyOptions::Check(std::string* error) const {
  // Each field's range is all there is to check.
  return CheckDeclaredRanges(*this, error);
}

std::string MeshSimplifySummary::Report() const {
  return StrCat("simplify: ", input_faces, " -> ", output_faces, " faces (",
                collapsed_edges, " edges collapsed, ", FormatDuration(seconds),
                ")");
}

TriangleMesh SimplifyMesh(const TriangleMesh& mesh,
                          const MeshSimplifyOptions& options,
                          MeshSimplifySummary* summary,
                          const std::string& source) {
  const auto start = std::chrono::steady_clock::now();
  std::string error;
  Require<OptionError>(options.Check(&error), error);
  RequireValidMesh(mesh, source);
  const MeshTopology topology = AnalyzeTopology(mesh);
  Require(topology.IsManifold() && topology.inconsistent_edges == 0, source,
          ": cannot be simplified, it is not manifold (", topology.Report(),
          "); repair it first");
  MeshSimplifySummary s;
  s.input_faces = mesh.faces.size();
  const bool active =
      (options.target_faces > 0 && options.target_faces < mesh.faces.size()) ||
      options.max_error_mm > 0.0;
  TriangleMesh out;
  if (!active) {
    out = mesh;
  } else {
    SurfaceMesh sm = internal::ToSurfaceMesh(mesh);
    Require(sm.number_of_faces() == mesh.faces.size(), source, ": ",
            mesh.faces.size() - sm.number_of_faces(),
            " faces could not be added as a manifold surface; repair it "
            "first");
    StopPredicate stop;
    if (options.target_faces > 0) {
      stop.min_edges = static_cast<size_t>(double(sm.number_of_edges()) *
                                           double(options.target_faces) /
                                           double(sm.number_of_faces()));
    }
    stop.max_cost = options.max_error_mm * options.max_error_mm;
    SMS::GarlandHeckbert_plane_policies<SurfaceMesh, Kernel> policies(sm);
    s.collapsed_edges =
        SMS::edge_collapse(sm, stop,
                           CGAL::parameters::get_cost(policies.get_cost())
                               .get_placement(policies.get_placement()));
    sm.collect_garbage();
    out = internal::FromSurfaceMesh(sm);
  }
  s.output_faces = out.faces.size();
  s.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
          .count();
  if (summary) *summary = s;
  return out;
}

}  // namespace ento3d
