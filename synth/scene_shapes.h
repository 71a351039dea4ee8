// Tessellated shapes the synthetic specimen is built from. The meshes are the
// specimen's exact surface: the renderer ray-casts them, so depth maps and
// truth/mesh.ply agree by construction. Tessellation is fine enough that the
// mesh stays within `tolerance_mm` of the ideal smooth shape.
#pragma once

#include <functional>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "core/point_cloud.h"

namespace ento3d {

// Scales the ellipsoid's radial extent at a point of its long axis:
// `s` runs from -1 (one pole) to 1 (the other); returns a factor near 1.
using RadialProfile = std::function<double(double s)>;

// A closed ellipsoid with semi-axes `radii` along its local x, y, z, placed by
// world_from_local (rotation, then centre). Rings run around local x, the
// long axis; `profile` (optional) modulates the y/z radii along it, e.g. for
// the grooves between abdominal segments. Vertex normals included.
TriangleMesh MakeEllipsoidMesh(const Eigen::Vector3d& centre,
                               const Eigen::Matrix3d& rotation,
                               const Eigen::Vector3d& radii,
                               double tolerance_mm,
                               const RadialProfile& profile = nullptr);

// A closed tube swept along a smooth (Catmull-Rom) curve through `points`,
// with the radius interpolated linearly along the curve between `radii`
// (one per point); flat cap at the start, pointed cap at the end. Used for
// legs and antennae.
TriangleMesh MakeTubeMesh(const std::vector<Eigen::Vector3d>& points,
                          const std::vector<double>& radii,
                          double tolerance_mm);

// A thin closed slab of thickness `thickness` centred on the sheet spanned
// by the unit vectors `u` (length direction) and `v` (width direction) from
// `origin`: mid-surface points origin + s*length*u + (centre(s) +
// t*half_width(s))*v for s in [0, 1], t in [-1, 1], offset by
// +-thickness/2 along u x v, and joined by a side wall around the rim.
// Outward oriented; half_width must stay positive. Used for the wings.
TriangleMesh MakeSlabMesh(const Eigen::Vector3d& origin,
                          const Eigen::Vector3d& u, const Eigen::Vector3d& v,
                          double length,
                          const std::function<double(double)>& half_width,
                          const std::function<double(double)>& centre,
                          double thickness, int length_steps, int width_steps);

// Area-weighted vertex normals from the faces.
void ComputeVertexNormals(TriangleMesh* mesh);

}  // namespace ento3d
