// Test scenes for the adjustments: points on an insect-sized ellipsoid seen
// through a (true) rig, with noisy observations.
#pragma once

#include "core/reconstruction.h"
#include "core/rig_model.h"

namespace ento3d::testing {

// A 640x480 reference rig (the paper's field of view) at 150 mm.
RigConfig SmallRig();

// The nominal rig perturbed like a real one: angle errors of ~0.5 deg,
// 0.3 mm axis offsets, 1% focal error (no pan zero offset: that is gauge).
// `with_equivalent_parts` adds a tilt zero offset and a camera offset,
// which the adjustment can only absorb into equivalent parameters.
RigConfig PerturbedRig(const RigConfig& nominal,
                       bool with_equivalent_parts = false);

// `num_points` points on a 14 x 6 x 6 mm ellipsoid observed by every view of
// `truth` that faces them, with Gaussian pixel noise; poses and camera are
// the true ones.
Reconstruction MakeObservedScene(const RigModel& truth, int num_points,
                                 double noise_px, unsigned seed);

}  // namespace ento3d::testing
