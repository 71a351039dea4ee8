// Private to mesh/: closing an open, repaired surface (mesh_close.cc), the
// last step of RepairMesh.
#pragma once

#include <cstddef>
#include <set>

#include "mesh/internal/cgal_mesh.h"

namespace ento3d::internal {

struct CloseStats {
  size_t membrane_faces = 0;       // one-sided sheets made two-sided
  double membrane_area_mm2 = 0.0;  // one side
  size_t fold_faces = 0;           // inside-out regions turned around
  size_t holes_filled = 0;
  size_t holes_left = 0;  // longer than the bound, or the fill failed
};

// Membranes (wings): open sheets with outside behind them. A face is on a
// membrane when a ray from it against its normal meets no surface, or meets
// one from the front (a closed part's inward ray meets its far wall from
// behind); only such faces connected to a border count, so the wall facing
// a hole is not taken for a sheet, and only regions of which between a
// quarter and three quarters of the vertices are in `seen_from_behind`
// (points whose normal, facing the view that saw it, points against the
// surface's): a sheet seen from one side only (a cap, a bowl) may hide a
// volume and stays open; and only regions whose face normals share one axis
// (a half-tube seen from both sides is a partly folded leg, not a wing).
// Islands of fewer than 64 surface faces among membrane or fold faces go
// with their neighbours, and smaller pieces the cuts leave are dropped (each
// would become a closed pillow counting its area twice more). A
// region seen from behind at more than three quarters of its vertices is a part
// the surface reconstruction folded inside out (a leg joined to the body at its
// root: orienting the whole component cannot turn it), not a sheet (doubling
// those inflated the legs): it is cut off, reversed, and its openings are
// filled with the other holes. Folds are also found in regions without a
// border (a part turned inside out within a closed stretch) (docs/tuning.md:
// MeshRepairOptions::close_max_hole_fraction). Each
// membrane becomes a separate closed component of zero volume (the sheet and a
// reversed copy sharing the sheet's border), counting both sides of the
// membrane in the area as the specimen's exterior does. What remains open is
// filled (triangulated, refined, faired) where the bounding box of the hole's
// border has a diagonal of at most `max_hole_mm`.
void CloseSurface(const std::set<Point3>& seen_from_behind, double max_hole_mm,
                  SurfaceMesh* sm, CloseStats* stats);

}  // namespace ento3d::internal
