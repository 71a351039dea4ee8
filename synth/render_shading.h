// Surface appearance of the synthetic specimen: procedural solid texture
// (albedo) and the wings' veined, translucent membrane. Every function is
// band-limited by the pixel footprint (millimetres covered by one pixel at
// the point) so that detail below the image's resolution averages out
// instead of aliasing.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "synth/scene_specimen.h"

namespace ento3d {

// Linear RGB albedo of an opaque part (body, legs, antennae) at a point.
Eigen::Vector3f SurfaceAlbedo(const SpecimenPrimitive& primitive,
                              const SpecimenOptions& options,
                              const Eigen::Vector3f& point_mm,
                              float footprint_mm);

// Opacity of a wing at a point (membrane, darker and more opaque veins) and
// its albedo there.
float WingOpacity(const SpecimenPrimitive& wing, const SpecimenOptions& options,
                  const Eigen::Vector3f& point_mm, float footprint_mm,
                  Eigen::Vector3f* albedo);

}  // namespace ento3d
