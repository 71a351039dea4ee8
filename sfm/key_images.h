// Key image selection for dense sequences: KLT-tracks corners from the last
// key image into the following frames and keeps a frame once the median
// flow shows enough parallax, or the frame before it once too few corners
// survive (too little overlap left), so near-duplicates and stills are
// skipped without losing the chain of overlaps.
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace ento3d {

struct KeyImageOptions {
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

struct KeyImageSelection {
  std::vector<int> keys;     // indices into the frames, ascending
  std::vector<int> skipped;  // the others
};

// `frames` are 8-bit grey images of one size, in sequence order. The first
// frame is always a key image.
KeyImageSelection SelectKeyImages(const std::vector<cv::Mat>& frames,
                                  const KeyImageOptions& options);

}  // namespace ento3d
