// Decimation by edge collapse (CGAL Surface_mesh_simplification,
// Garland-Heckbert quadrics), to a face count or a geometric error, keeping
// the mesh manifold. Vertex colours follow the nearest original vertex.
#pragma once

#include <string>

#include "core/option_set.h"
#include "core/point_cloud.h"

namespace ento3d {

struct MeshSimplifyOptions {
  // Stop at this many faces or fewer; 0 = no count target.
  size_t target_faces = 0;
  // Stop before a collapse whose quadric error exceeds this distance in mm
  // (the square root of the sum of squared distances to the original planes
  // around the edge, so a bound a few times the tolerated deviation);
  // 0 = no error bound. With both 0 nothing is collapsed.
  double max_error_mm = 0.0;

  bool Check(std::string* error) const;
};

// Its fields, declared once (core/option_set.h): the decimation flags of
// `ento3d mesh` and their ranges.
void DescribeOptions(OptionSet<MeshSimplifyOptions>* set);

struct MeshSimplifySummary {
  size_t input_faces = 0;
  size_t output_faces = 0;
  size_t collapsed_edges = 0;
  double seconds = 0.0;
  std::string Report() const;
};

// The mesh must be manifold (as RepairMesh leaves it); throws Error naming
// `source` otherwise.
TriangleMesh SimplifyMesh(const TriangleMesh& mesh,
                          const MeshSimplifyOptions& options,
                          MeshSimplifySummary* summary,
                          const std::string& source = "the mesh");

}  // namespace ento3d
