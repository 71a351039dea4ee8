#include "sfm/rig_refinement_rounds.h"

#include "core/rig_model.h"

namespace ento3d {

RigRefinementRounds::RigRefinementRounds(
    const RigConfig& nominal, const RigBundleAdjustmentOptions& options,
    int rounds)
    : nominal_(nominal),
      current_(nominal),
      options_(options),
      rounds_(rounds) {}

std::string RigRefinementRounds::Adjust(int round,
                                        Reconstruction* reconstruction) {
  RigBundleAdjustmentOptions round_options = options_;
  const bool last_round = round >= rounds_ - 1;
  round_options.compute_covariance = options_.compute_covariance && last_round;
  last_ = RigBundleAdjust(RigModel(current_), round_options, reconstruction,
                          &nominal_.geometry);
  last_.initial_geometry = nominal_.geometry;
  last_.initial_camera_params = RigModel(nominal_).MakeCamera().params;
  // Without a covariance (earlier rounds) this keeps the estimate.
  KeepNominalRigUnlessSignificant(nominal_, round_options, reconstruction,
                                  &last_);
  current_.geometry = last_.geometry;
  // Includes a points-only adjustment on the nominal rig, when kept.
  solve_seconds_ += last_.report.solve_seconds;
  return last_.FullReport();
}

}  // namespace ento3d
