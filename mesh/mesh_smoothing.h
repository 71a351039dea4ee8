// Taubin's lambda|mu smoothing of a finished mesh (Taubin 1995, "A signal
// processing approach to fair surface design"): alternate steps of the
// umbrella operator with a positive and a negative weight remove the
// roughness at the scale of a few edges that an interpolating surface keeps
// from noisy points, without the shrinking of plain Laplacian smoothing.
#pragma once

#include <string>

#include "core/option_set.h"
#include "core/point_cloud.h"

namespace ento3d {

struct MeshSmoothingOptions {
  // Pairs of steps (one lambda, one mu); 0 disables the smoothing. 20
  // removes the excess area of a DAISY mesh (docs/tuning.md:
  // MeshSmoothingOptions::iterations).
  int iterations = 20;
  // Weight of the shrinking step, in (0, 1).
  double lambda = 0.5;
  // Weight of the inflating step, negative with |mu| > lambda; the
  // pass-band frequency is 1/lambda + 1/mu (0.113 for the defaults).
  double mu = -0.53;

  bool Check(std::string* error) const;
};

// Its fields, declared once (core/option_set.h): the smoothing flags of `ento3d
// mesh` and their ranges.
void DescribeOptions(OptionSet<MeshSmoothingOptions>* set);

struct MeshSmoothingSummary {
  int iterations = 0;
  size_t vertices = 0;  // distinct positions moved
  double area_before_mm2 = 0.0;
  double area_after_mm2 = 0.0;
  double seconds = 0.0;
  std::string Report() const;
};

// Smooths `mesh` in place. Vertices at one position (a two-sided wing's
// border on itself and on the body, as the closing leaves them) move as one
// vertex whose neighbours are all of theirs, so the two sides of a wing stay
// on each other and the wing on the body. Faces and attributes are kept.
// Throws OptionError for bad options.
void SmoothMesh(const MeshSmoothingOptions& options, TriangleMesh* mesh,
                MeshSmoothingSummary* summary);

}  // namespace ento3d
