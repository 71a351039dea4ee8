#include "synth/metric_stats.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "synth/truth_io.h"

namespace ento3d {

ErrorStats Summarize(std::vector<double> values) {
  ErrorStats stats;
  stats.count = values.size();
  if (values.empty()) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    stats.mean = stats.median = stats.rms = stats.max = nan;
    return stats;
  }
  double sum = 0.0, sum_sq = 0.0,
         max = -std::numeric_limits<double>::infinity();
  for (const double v : values) {
    sum += v;
    sum_sq += v * v;
    max = std::max(max, v);
  }
  const size_t n = values.size();
  stats.mean = sum / n;
  stats.rms = std::sqrt(sum_sq / n);
  stats.max = max;
  // Median: the mean of the two middle values for an even count.
  const size_t mid = n / 2;
  std::nth_element(values.begin(), values.begin() + mid, values.end());
  stats.median = values[mid];
  if (n % 2 == 0) {
    const double below =
        *std::max_element(values.begin(), values.begin() + mid);
    stats.median = 0.5 * (stats.median + below);
  }
  return stats;
}

ErrorStats Summarize(const std::vector<float>& values) {
  return Summarize(std::vector<double>(values.begin(), values.end()));
}

double ShareWithin(const std::vector<float>& values, double threshold) {
  if (values.empty()) return std::numeric_limits<double>::quiet_NaN();
  size_t within = 0;
  for (const float v : values) within += v <= threshold;
  return static_cast<double>(within) / values.size();
}

double FScore(double precision, double recall) {
  if (!(precision > 0.0) || !(recall > 0.0)) return 0.0;
  return 2.0 * precision * recall / (precision + recall);
}

ThresholdScores ScoreAtThreshold(const std::vector<float>& accuracy_mm,
                                 const std::vector<float>& completeness_mm,
                                 double tau_mm) {
  ThresholdScores scores;
  scores.tau_mm = tau_mm;
  scores.precision = ShareWithin(accuracy_mm, tau_mm);
  // No true surface in this part: completeness is undefined, not zero.
  scores.completeness = ShareWithin(completeness_mm, tau_mm);
  scores.fscore = FScore(scores.precision, scores.completeness);
  return scores;
}

std::string PartLabelName(int label) {
  if (label >= 0 && label <= static_cast<int>(SpecimenPart::kWing)) {
    return SpecimenPartName(static_cast<SpecimenPart>(label));
  }
  return "label " + std::to_string(label);
}

}  // namespace ento3d
