// What an adjustment reports: residuals before and after, the views whose
// residuals stay high, and solver facts. Shared by the rig-model and the
// pose-prior adjustments.
#pragma once

#include <string>
#include <vector>

#include "core/reconstruction.h"

namespace ento3d {

struct ResidualStats {
  double mean_px = 0;
  double median_px = 0;
  double p90_px = 0;
  long observations = 0;
};

// Reprojection errors of every observation of the reconstruction.
ResidualStats ComputeResidualStats(const Reconstruction& reconstruction);

struct ViewResidual {
  std::string name;
  double mean_px = 0;
  long observations = 0;
};

// Mean residual per image; `flagged` gets those above `factor` times the
// median of the per-view means.
std::vector<ViewResidual> PerViewResiduals(const Reconstruction& reconstruction,
                                           double factor,
                                           std::vector<std::string>* flagged);

struct AdjustmentReport {
  ResidualStats before, after;
  int iterations = 0;
  std::string termination;
  double solve_seconds = 0;
  long residual_blocks = 0;
  std::vector<ViewResidual> views;
  std::vector<std::string> flagged_views;   // residuals stay high
  std::vector<std::string> excluded_views;  // not adjusted, with the reason
};

// Fills `after`, `views` and `flagged_views` once the adjusted values are
// written back (recomputes every point's error first).
void FinishAdjustmentReport(double flag_factor, Reconstruction* reconstruction,
                            AdjustmentReport* report);

}  // namespace ento3d
