// Repair of a reconstructed surface (CGAL Polygon_mesh_processing): a
// manifold, consistently oriented mesh without degenerate faces, tiny
// components or small holes; self-intersections removed or reported.
#pragma once

#include <string>

#include "core/option_set.h"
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
  // Closing, last: membranes (open sheets seen from both sides: wings) are
  // made two-sided, closed and of zero volume, and what is still open is
  // filled and faired where the diagonal of the bounding box of the hole's
  // border is at most this fraction of the mesh's bounding-box diagonal; 0
  // closes nothing. Membranes are found by the input's vertex normals (the
  // cloud's, facing the views that saw each point: densify's): between a
  // quarter and three quarters of a sheet's vertices must be seen from
  // behind; regions seen from behind at more than three quarters are folds
  // turned inside out, and are turned around. Without normals only holes
  // are filled. A filled hole is a guess at unseen surface: the summary
  // counts them (docs/tuning.md: MeshRepairOptions::close_max_hole_fraction).
  double close_max_hole_fraction = 0.3;

  bool Check(std::string* error) const;
};

// Its fields, declared once (core/option_set.h): the repair flags of `ento3d
// mesh` and their ranges.
void DescribeOptions(OptionSet<MeshRepairOptions>* set);

struct MeshRepairSummary {
  size_t input_faces = 0;
  size_t soup_repairs = 0;  // duplicate/degenerate polygons dropped
  size_t components_removed = 0;
  size_t holes_filled = 0;
  size_t holes_left = 0;  // larger than max_hole_edges
  size_t self_intersections_found = 0;
  size_t self_intersections_left = 0;
  size_t membrane_faces = 0;       // made two-sided by the closing
  size_t fold_faces = 0;           // inside-out regions turned around
  double membrane_area_mm2 = 0.0;  // one side
  size_t closing_holes_filled = 0;
  size_t closing_holes_left = 0;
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
