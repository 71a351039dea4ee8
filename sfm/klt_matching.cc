#include "sfm/klt_matching.h"

#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "core/error.h"
#include "sfm/feature_matching.h"

namespace ento3d {

void DescribeOptions(OptionSet<KltMatchOptions>* set) {
  using O = KltMatchOptions;
  set->Add("window-px", &O::window_px,
           "Side of the Lucas-Kanade window, pixels (odd)")
      .Range(5, 101);
  set->Add("pyramid-levels", &O::pyramid_levels,
           "Pyramid levels above the full image")
      .Range(0, 8);
  set->Add("forward-backward-px", &O::forward_backward_px,
           "Largest distance between a point and its track there and back, "
           "pixels")
      .Above(0);
  set->Add("min-patch-correlation", &O::min_patch_correlation,
           "Least normalised cross-correlation of the patches around a point "
           "and its track")
      .AtLeast(-1)
      .Below(1);
  set->Add("patch-px", &O::patch_px, "Side of the correlated patches, pixels")
      .Range(3, 51);
  set->Add("max-snap-px", &O::max_snap_px,
           "Largest distance from the tracked position to the matched "
           "keypoint, pixels")
      .Above(0);
}

bool KltMatchOptions::Check(std::string* error) const {
  if (!CheckDeclaredRanges(*this, error)) return false;
  if (window_px % 2 == 0) {
    *error = StrCat("window-px = ", window_px, ": must be odd");
    return false;
  }
  return true;
}

namespace {

// Normalised cross-correlation of the patches of side `side` centred on
// `pa` in `a` and on `pb` in `b` (sub-pixel); -1 for a flat patch.
double PatchCorrelation(const cv::Mat& a, cv::Point2f pa, const cv::Mat& b,
                        cv::Point2f pb, int side) {
  cv::Mat patch_a, patch_b;
  cv::getRectSubPix(a, cv::Size(side, side), pa, patch_a, CV_32F);
  cv::getRectSubPix(b, cv::Size(side, side), pb, patch_b, CV_32F);
  cv::Scalar mean_a, dev_a, mean_b, dev_b;
  cv::meanStdDev(patch_a, mean_a, dev_a);
  cv::meanStdDev(patch_b, mean_b, dev_b);
  if (dev_a[0] < 1e-3 || dev_b[0] < 1e-3) return -1;
  const double cross =
      cv::mean((patch_a - mean_a[0]).mul(patch_b - mean_b[0]))[0];
  return cross / (dev_a[0] * dev_b[0]);
}

}  // namespace

std::vector<std::pair<int, int>> MatchByTracking(
    const cv::Mat& gray_a, const std::vector<cv::KeyPoint>& a,
    const cv::Mat& gray_b, const std::vector<cv::KeyPoint>& b,
    const KltMatchOptions& options) {
  std::string error;
  Require<OptionError>(options.Check(&error), error);
  Require(gray_a.type() == CV_8UC1 && gray_b.type() == CV_8UC1 &&
              gray_a.size() == gray_b.size() && !gray_a.empty(),
          "klt: needs two 8-bit grey images of one size");
  if (a.empty() || b.empty()) return {};
  std::vector<cv::Point2f> start, there, back;
  cv::KeyPoint::convert(a, start);
  std::vector<uchar> status_there, status_back;
  std::vector<float> errors;
  const cv::Size window(options.window_px, options.window_px);
  cv::calcOpticalFlowPyrLK(gray_a, gray_b, start, there, status_there, errors,
                           window, options.pyramid_levels);
  cv::calcOpticalFlowPyrLK(gray_b, gray_a, there, back, status_back, errors,
                           window, options.pyramid_levels);
  std::vector<int> tracked;  // indices into a
  std::vector<cv::Point2d> landed;
  for (size_t i = 0; i < start.size(); ++i) {
    if (!status_there[i] || !status_back[i]) continue;
    if (cv::norm(back[i] - start[i]) > options.forward_backward_px) continue;
    if (PatchCorrelation(gray_a, start[i], gray_b, there[i], options.patch_px) <
        options.min_patch_correlation) {
      continue;
    }
    tracked.push_back(static_cast<int>(i));
    landed.emplace_back(there[i]);
  }
  std::vector<cv::Point2d> detected;
  detected.reserve(b.size());
  for (const cv::KeyPoint& kp : b) detected.emplace_back(kp.pt);
  std::vector<std::pair<int, int>> matches;
  for (const auto& [t, j] :
       MatchNearestPoints(landed, detected, options.max_snap_px)) {
    matches.emplace_back(tracked[t], j);
  }
  return matches;
}

}  // namespace ento3d
