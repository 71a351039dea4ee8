#include "sfm/adjustment_report.h"

#include <algorithm>
#include <map>

namespace ento3d {
namespace {

double Percentile(std::vector<double> values, double q) {
  if (values.empty()) return 0;
  const size_t k = std::min(values.size() - 1,
                            static_cast<size_t>(q * (values.size() - 1) + 0.5));
  std::nth_element(values.begin(), values.begin() + k, values.end());
  return values[k];
}

}  // namespace

ResidualStats ComputeResidualStats(const Reconstruction& reconstruction) {
  std::vector<double> errors;
  for (const auto& [id, point] : reconstruction.points3D()) {
    for (const TrackElement& e : point.track)
      errors.push_back(reconstruction.ReprojectionError(id, e));
  }
  ResidualStats stats;
  stats.observations = static_cast<long>(errors.size());
  if (errors.empty()) return stats;
  double sum = 0;
  for (double e : errors) sum += e;
  stats.mean_px = sum / errors.size();
  stats.median_px = Percentile(errors, 0.5);
  stats.p90_px = Percentile(errors, 0.9);
  return stats;
}

std::vector<ViewResidual> PerViewResiduals(const Reconstruction& reconstruction,
                                           double factor,
                                           std::vector<std::string>* flagged) {
  std::map<image_t, std::pair<double, long>> sums;
  for (const auto& [id, point] : reconstruction.points3D()) {
    for (const TrackElement& e : point.track) {
      auto& s = sums[e.image_id];
      s.first += reconstruction.ReprojectionError(id, e);
      ++s.second;
    }
  }
  std::vector<ViewResidual> views;
  std::vector<double> means;
  for (const auto& [id, s] : sums) {
    views.push_back(
        {reconstruction.image(id).name, s.first / s.second, s.second});
    means.push_back(views.back().mean_px);
  }
  const double median = Percentile(means, 0.5);
  if (flagged != nullptr) {
    for (const ViewResidual& v : views) {
      if (v.mean_px > factor * median && v.mean_px > 1.0)
        flagged->push_back(v.name);
    }
  }
  return views;
}

void FinishAdjustmentReport(double flag_factor, Reconstruction* reconstruction,
                            AdjustmentReport* report) {
  reconstruction->UpdateReprojectionErrors();
  report->after = ComputeResidualStats(*reconstruction);
  report->views =
      PerViewResiduals(*reconstruction, flag_factor, &report->flagged_views);
}

}  // namespace ento3d
