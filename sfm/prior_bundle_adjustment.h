// Pose-prior weighted bundle adjustment: free poses, each pulled toward its
// prior (the rig's analytic pose) with weights from stated uncertainties,
// and per-observation weights that trust short tracks less (the weighted
// adjustment of the UAV paper, docs/methods.md §3).
#pragma once

#include <map>
#include <string>
#include <vector>

#include "core/option_set.h"
#include "core/reconstruction.h"
#include "sfm/adjustment_report.h"

namespace ento3d {

struct PriorBundleAdjustmentOptions {
  // One standard deviation of the prior poses (rig.yaml "uncertainty").
  double rotation_sigma_deg = 1.0;
  double position_sigma_mm = 1.0;
  bool refine_focal_length = true;
  bool refine_principal_point = false;
  bool refine_extra_params = false;
  // Observations of points seen in fewer images than this get a weight of
  // sqrt((length - 1) / (this - 1)); longer tracks weigh 1.
  int full_weight_track_length = 3;
  std::string loss = "cauchy";  // "cauchy", "huber" or "none"
  double loss_scale_px = 2.0;
  int max_iterations = 100;
  int num_threads = 2;
  double flag_factor = 3.0;  // views above this multiple of the median view's
                             // residual are flagged

  bool Check(std::string* error) const;
};

// Its settings, declared once (core/option_set.h): the flags of
// `ento3d refine` (with a prior- prefix), its rig.yaml keys and its ranges.
void DescribeOptions(OptionSet<PriorBundleAdjustmentOptions>* set);

struct PoseChange {
  std::string name;
  double rotation_deg = 0;
  double centre_mm = 0;
};

struct PriorBundleAdjustmentSummary {
  AdjustmentReport report;
  std::vector<PoseChange> changes;  // against the prior, per image
  std::string FullReport() const;
};

// Adjusts `reconstruction` in place. `priors` maps image ids to their prior
// cam_from_world; an image without a prior is adjusted freely (it then
// relies on its observations alone).
// Throws Error for bad options, a NaN prior or a reconstruction without
// observations.
PriorBundleAdjustmentSummary PriorBundleAdjust(
    const std::map<image_t, Rigid3>& priors,
    const PriorBundleAdjustmentOptions& options,
    Reconstruction* reconstruction);

}  // namespace ento3d
