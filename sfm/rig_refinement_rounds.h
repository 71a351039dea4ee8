// The rig-model adjustment as `ento3d refine --refiner rig` runs it: one
// round after each of colmap's re-triangulations, each starting from the
// previous round's estimate, with the priors always on the nominal rig.
// Only the last round computes the covariance (it costs more than the solve
// on a full rig) and, with it, applies the significance test of
// RigBundleAdjustmentOptions::min_significance_sigmas.
#pragma once

#include <string>

#include "core/reconstruction.h"
#include "core/rig_model.h"
#include "sfm/rig_bundle_adjustment.h"

namespace ento3d {

class RigRefinementRounds {
 public:
  RigRefinementRounds(const RigConfig& nominal,
                      const RigBundleAdjustmentOptions& options, int rounds);

  // Round `round` (0-based, of `rounds`): adjusts `reconstruction` in place
  // and returns the round's report for the log.
  std::string Adjust(int round, Reconstruction* reconstruction);

  // The last round's summary, its initial values the nominal rig's.
  const RigBundleAdjustmentSummary& last() const { return last_; }
  // Ceres time over all rounds so far, seconds.
  double solve_seconds() const { return solve_seconds_; }

 private:
  RigConfig nominal_;
  RigConfig current_;  // the estimate the next round starts from
  RigBundleAdjustmentOptions options_;
  int rounds_;
  RigBundleAdjustmentSummary last_;
  double solve_seconds_ = 0;
};

}  // namespace ento3d
