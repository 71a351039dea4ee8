// Key image selection for dense sequences: KLT-tracks corners from the last
// key image into the following frames and keeps a frame once the median
// flow shows enough parallax, or the frame before it once too few corners
// survive (too little overlap left), so near-duplicates and stills are
// skipped without losing the chain of overlaps.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/option_set.h"

namespace ento3d {

enum class KeyImageMethod {
  // KLT-tracked corners (SelectKeyImages below).
  kTracking,
  // The UAV paper's principal component points of each image's features
  // (SelectKeyImagesByPcp in principal_component_points.h).
  kPrincipalComponentPoints,
};

struct KeyImageOptions {
  // How the flow between a key image and a later frame is measured.
  KeyImageMethod method = KeyImageMethod::kTracking;
  // Median corner flow, as a fraction of the image diagonal, that makes a
  // frame the next key image.
  double min_flow_fraction = 0.03;
  // A frame whose tracked fraction of corners falls below this ends the
  // search; the frame before it becomes the key image.
  double min_tracked_fraction = 0.5;
  // Corners tracked from each key image.
  int corners = 400;
  // Images are tracked at most this wide (pixels), for speed.
  int max_width = 640;
  bool Check(std::string* error) const;
};

// Its fields, declared once (core/option_set.h): the flags of `ento3d
// sfm` and usfm_bench.
void DescribeOptions(OptionSet<KeyImageOptions>* set);

struct KeyImageSelection {
  std::vector<int> keys;     // indices into the frames, ascending
  std::vector<int> skipped;  // the others
};

// The flow from a key image to a later frame, however it is measured.
struct KeyFlow {
  double median_px = 0;         // median displacement of the points
  double tracked_fraction = 0;  // share of the key's points found again
};

// The flow of `points` points of which those found again moved by
// `lengths` (pixels): their median and the found share. Shared by the
// selectors.
KeyFlow FlowFromLengths(std::vector<double> lengths, size_t points);

// The selection rule every method shares: walks the `frames` from key 0;
// a frame whose flow from the current key reaches min_flow_fraction x
// `diagonal_px` becomes the next key, and when the tracked fraction falls
// below min_tracked_fraction the frame before it does.
KeyImageSelection WalkKeyImages(
    int frames, double diagonal_px, const KeyImageOptions& options,
    const std::function<KeyFlow(int key, int frame)>& flow_from_key);

// `frames` are 8-bit grey images of one size, in sequence order. The first
// frame is always a key image.
KeyImageSelection SelectKeyImages(const std::vector<cv::Mat>& frames,
                                  const KeyImageOptions& options);

}  // namespace ento3d
