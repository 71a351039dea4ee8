// Repair of a reconstructed surface (CGAL Polygon_mesh_processing): a
// manifold, consistently oriented mesh without degenerate faces, tiny
// components or small holes; self-intersections removed or reported.
#pragma once

#include <string>

#include "core/point_cloud.h"

namespace ento3d {

struct MeshRepairOptions {
  // Components with fewer faces than this fraction of the largest one are
  // removed (dust around the specimen); 0 keeps all.
  double min_component_fraction = 0.01;
  // Holes bounded by at most this many edges are filled (triangulated and
  // faired); 0 fills none. Larger openings (trimmed gaps) stay open.
  int max_hole_edges = 60;
  // Faces involved in self-intersections are removed and the holes refilled.
  bool remove_self_intersections = true;

  bool Check(std::string* error) const;
};

struct MeshRepairSummary {
  size_t input_faces = 0;
  size_t soup_repairs = 0;  // duplicate/degenerate polygons dropped
  size_t components_removed = 0;
  size_t holes_filled = 0;
  size_t holes_left = 0;  // larger than max_hole_edges
  size_t self_intersections_found = 0;
  size_t self_intersections_left = 0;
  size_t output_faces = 0;
  bool closed = false;
  bool manifold = false;
  double seconds = 0.0;
  std::string Report() const;
};

// Throws Error naming `source` for an empty or malformed mesh.
TriangleMesh RepairMesh(const TriangleMesh& mesh,
                        const MeshRepairOptions& options,
                        MeshRepairSummary* summary,
                        const std::string& source = "the mesh");

}  // namespace ento3d
