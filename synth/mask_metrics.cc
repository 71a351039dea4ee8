#include "synth/mask_metrics.h"

#include <cmath>
#include <limits>

#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "synth/truth_io.h"

namespace ento3d {
namespace {

double Ratio(int64_t numerator, int64_t denominator) {
  return denominator > 0 ? static_cast<double>(numerator) / denominator
                         : std::numeric_limits<double>::quiet_NaN();
}

// Specimen pixels with a 4-neighbour of background (the image border does
// not count as background).
cv::Mat Boundary(const cv::Mat& binary) {
  cv::Mat eroded;
  cv::erode(binary, eroded, cv::getStructuringElement(cv::MORPH_CROSS, {3, 3}),
            {-1, -1}, 1, cv::BORDER_REPLICATE);
  return binary & ~eroded;
}

// Distance from every pixel to the nearest boundary pixel (infinite-ish
// when there is none).
cv::Mat DistanceToBoundary(const cv::Mat& boundary) {
  cv::Mat distance;
  if (cv::countNonZero(boundary) == 0) {
    distance = cv::Mat(boundary.size(), CV_32F,
                       cv::Scalar(std::numeric_limits<float>::max()));
    return distance;
  }
  const cv::Mat not_boundary = boundary == 0;
  cv::distanceTransform(not_boundary, distance, cv::DIST_L2,
                        cv::DIST_MASK_PRECISE);
  return distance;
}

int64_t CountMatched(const cv::Mat& boundary, const cv::Mat& distance,
                     double tolerance) {
  const cv::Mat matched = boundary & (distance <= tolerance);
  return cv::countNonZero(matched);
}

}  // namespace

bool MaskMetricsOptions::Check(std::string* error) const {
  if (!(boundary_tolerance_px >= 0.0) ||
      !std::isfinite(boundary_tolerance_px)) {
    *error = StrCat("boundary_tolerance_px = ", boundary_tolerance_px,
                    ": must be zero or positive");
    return false;
  }
  if (threshold < 1 || threshold > 255) {
    *error = StrCat("threshold = ", threshold, ": must be in 1..255");
    return false;
  }
  return true;
}

void MaskCounts::Add(const MaskCounts& o) {
  true_positive += o.true_positive;
  false_positive += o.false_positive;
  false_negative += o.false_negative;
  estimate_boundary += o.estimate_boundary;
  estimate_boundary_matched += o.estimate_boundary_matched;
  truth_boundary += o.truth_boundary;
  truth_boundary_matched += o.truth_boundary_matched;
  for (const auto& [label, n] : o.part_pixels) part_pixels[label] += n;
  for (const auto& [label, n] : o.part_covered) part_covered[label] += n;
}

MaskCounts CountMask(const cv::Mat& estimate, const cv::Mat& truth,
                     const cv::Mat& labels, const MaskMetricsOptions& options) {
  std::string why;
  Require<OptionError>(options.Check(&why), "mask metrics: ", why);
  Require(truth.type() == CV_8UC1 && estimate.type() == CV_8UC1,
          "mask metrics: masks must be 8-bit, single channel");
  Require(estimate.size() == truth.size(), "mask metrics: the mask is ",
          estimate.cols, "x", estimate.rows, " but the truth is ", truth.cols,
          "x", truth.rows);
  const cv::Mat e = estimate >= options.threshold;
  const cv::Mat t = truth >= options.threshold;
  MaskCounts counts;
  counts.true_positive = cv::countNonZero(e & t);
  counts.false_positive = cv::countNonZero(e & ~t);
  counts.false_negative = cv::countNonZero(~e & t);

  const cv::Mat e_boundary = Boundary(e), t_boundary = Boundary(t);
  counts.estimate_boundary = cv::countNonZero(e_boundary);
  counts.truth_boundary = cv::countNonZero(t_boundary);
  counts.estimate_boundary_matched =
      CountMatched(e_boundary, DistanceToBoundary(t_boundary),
                   options.boundary_tolerance_px);
  counts.truth_boundary_matched =
      CountMatched(t_boundary, DistanceToBoundary(e_boundary),
                   options.boundary_tolerance_px);

  if (!labels.empty()) {
    Require(labels.size() == truth.size() && labels.channels() == 1,
            "mask metrics: the label image must be single channel, ",
            truth.cols, "x", truth.rows);
    cv::Mat label_ints;
    labels.convertTo(label_ints, CV_32S);
    for (int r = 0; r < label_ints.rows; ++r) {
      const int* label = label_ints.ptr<int>(r);
      const uchar* covered = e.ptr<uchar>(r);
      for (int c = 0; c < label_ints.cols; ++c) {
        if (label[c] == 0) continue;
        ++counts.part_pixels[label[c]];
        if (covered[c]) ++counts.part_covered[label[c]];
      }
    }
  }
  return counts;
}

MaskScores ScoreMask(const MaskCounts& c) {
  MaskScores s;
  const int64_t union_pixels =
      c.true_positive + c.false_positive + c.false_negative;
  s.iou = union_pixels > 0 ? Ratio(c.true_positive, union_pixels) : 1.0;
  s.precision = Ratio(c.true_positive, c.true_positive + c.false_positive);
  s.recall = Ratio(c.true_positive, c.true_positive + c.false_negative);
  if (c.estimate_boundary == 0 && c.truth_boundary == 0) {
    s.boundary_precision = s.boundary_recall = s.boundary_f = 1.0;
  } else {
    s.boundary_precision =
        c.estimate_boundary > 0
            ? Ratio(c.estimate_boundary_matched, c.estimate_boundary)
            : 0.0;
    s.boundary_recall = c.truth_boundary > 0
                            ? Ratio(c.truth_boundary_matched, c.truth_boundary)
                            : 0.0;
    const double sum = s.boundary_precision + s.boundary_recall;
    s.boundary_f =
        sum > 0.0 ? 2.0 * s.boundary_precision * s.boundary_recall / sum : 0.0;
  }
  int64_t thin_pixels = 0, thin_covered = 0;
  for (const auto& [label, pixels] : c.part_pixels) {
    const auto it = c.part_covered.find(label);
    const int64_t covered = it == c.part_covered.end() ? 0 : it->second;
    s.part_recall[label] = Ratio(covered, pixels);
    if (IsThinPart(static_cast<SpecimenPart>(label))) {
      thin_pixels += pixels;
      thin_covered += covered;
    }
  }
  s.thin_recall = Ratio(thin_covered, thin_pixels);
  return s;
}

}  // namespace ento3d
