// One row of the refinement benchmarks' tables (refine_bench on synth,
// refine_temple_bench on templeRing): a variant's pose errors against the
// reference poses after a Sim3 alignment, and its times.
#pragma once

#include <string>
#include <vector>

#include "core/reconstruction.h"
#include "synth/pose_metrics.h"

namespace ento3d::bench {

struct PoseRow {
  std::string name;
  double rotation_mean = 0, rotation_max = 0, centre_mean = 0, centre_max = 0;
  double reprojection_px = 0;
  size_t points = 0;
  size_t registered = 0;
  std::vector<double> seconds;        // whole variant, per run
  std::vector<double> solve_seconds;  // our adjustments: Ceres only
  std::string note;
};

// Fills the row's pose errors: `estimate` against `reference`, Sim3-aligned.
inline void ScorePoses(const Reconstruction& estimate,
                       const Reconstruction& reference, PoseRow* row) {
  PoseMetricsOptions options;
  options.align = true;
  const PoseMetrics m = EvaluatePoses(estimate, reference, {}, options);
  row->rotation_mean = m.rotation_deg.mean;
  row->rotation_max = m.rotation_deg.max;
  row->centre_mean = m.centre_mm.mean;
  row->centre_max = m.centre_mm.max;
  row->registered = m.images.size();
}

}  // namespace ento3d::bench
