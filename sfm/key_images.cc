#include "sfm/key_images.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "core/error.h"

namespace ento3d {
namespace {

KeyFlow TrackCorners(const cv::Mat& from,
                     const std::vector<cv::Point2f>& corners,
                     const cv::Mat& to) {
  if (corners.empty()) return {};
  std::vector<cv::Point2f> moved;
  std::vector<uchar> status;
  std::vector<float> errors;
  cv::calcOpticalFlowPyrLK(from, to, corners, moved, status, errors,
                           cv::Size(21, 21), 3);
  std::vector<double> lengths;
  for (size_t i = 0; i < corners.size(); ++i)
    if (status[i]) lengths.push_back(cv::norm(moved[i] - corners[i]));
  return FlowFromLengths(std::move(lengths), corners.size());
}

}  // namespace

KeyFlow FlowFromLengths(std::vector<double> lengths, size_t points) {
  KeyFlow flow;
  if (points == 0) return flow;
  flow.tracked_fraction = static_cast<double>(lengths.size()) / points;
  if (lengths.empty()) return flow;
  std::nth_element(lengths.begin(), lengths.begin() + lengths.size() / 2,
                   lengths.end());
  flow.median_px = lengths[lengths.size() / 2];
  return flow;
}

void DescribeOptions(OptionSet<KeyImageOptions>* set) {
  using O = KeyImageOptions;
  set->AddChoice("method", &O::method, {"klt", "pcp"},
                 "How --key-images measures the motion from the last key "
                 "image: klt (tracked corners) or pcp (the features' three "
                 "principal component points, the UAV paper's compression)");
  set->Add("min-flow-fraction", &O::min_flow_fraction,
           "Median flow, as a fraction of the image diagonal, that makes a "
           "frame the next key image")
      .AtLeast(0)
      .Below(1);
  set->Add("min-tracked-fraction", &O::min_tracked_fraction,
           "Below this share of points found again, the frame before "
           "becomes the key image (fraction)")
      .AtLeast(0)
      .Below(1);
  set->Add("corners", &O::corners, "Corners tracked from each key image")
      .AtLeast(10);
  set->Add("max-width", &O::max_width,
           "Images are tracked at most this wide, pixels")
      .AtLeast(64);
}

bool KeyImageOptions::Check(std::string* error) const {
  return CheckDeclaredRanges(*this, error);
}

KeyImageSelection SelectKeyImages(const std::vector<cv::Mat>& frames,
                                  const KeyImageOptions& options) {
  std::string error;
  Require<OptionError>(options.Check(&error), error);
  if (frames.empty()) return {};
  const double scale =
      std::min(1.0, static_cast<double>(options.max_width) / frames[0].cols);
  std::vector<cv::Mat> small(frames.size());
  for (size_t i = 0; i < frames.size(); ++i) {
    Require(frames[i].type() == CV_8UC1 && frames[i].size() == frames[0].size(),
            "key image selection needs grey frames of one size");
    cv::resize(frames[i], small[i], cv::Size(), scale, scale, cv::INTER_AREA);
  }
  const double diagonal = std::hypot(small[0].cols, small[0].rows);
  int corners_of = -1;
  std::vector<cv::Point2f> corners;
  return WalkKeyImages(static_cast<int>(frames.size()), diagonal, options,
                       [&](int key, int frame) {
                         if (corners_of != key) {
                           cv::goodFeaturesToTrack(small[key], corners,
                                                   options.corners, 0.01, 8);
                           corners_of = key;
                         }
                         return TrackCorners(small[key], corners, small[frame]);
                       });
}

KeyImageSelection WalkKeyImages(
    int frames, double diagonal_px, const KeyImageOptions& options,
    const std::function<KeyFlow(int key, int frame)>& flow_from_key) {
  KeyImageSelection selection;
  if (frames <= 0) return selection;
  int key = 0;
  selection.keys.push_back(0);
  int frame = 1;
  while (frame < frames) {
    const KeyFlow flow = flow_from_key(key, frame);
    int next = -1;
    if (flow.tracked_fraction < options.min_tracked_fraction) {
      // Too little overlap: the previous frame (if it is not the key)
      // bridges the gap; otherwise this one has to.
      next = frame - 1 > key ? frame - 1 : frame;
    } else if (flow.median_px >= options.min_flow_fraction * diagonal_px) {
      next = frame;
    }
    if (next < 0) {
      ++frame;
      continue;
    }
    for (int skipped = key + 1; skipped < next; ++skipped)
      selection.skipped.push_back(skipped);
    key = next;
    selection.keys.push_back(key);
    frame = key + 1;
  }
  for (int skipped = key + 1; skipped < frames; ++skipped)
    selection.skipped.push_back(skipped);
  return selection;
}

}  // namespace ento3d
