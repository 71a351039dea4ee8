// Specimen masks scored against the true ones: IoU, precision and recall of
// the specimen pixels, the boundary F-score (boundary pixels matched within
// a tolerance, as in DAVIS), and the recall of each part's true pixels from
// the label image (how much of the legs, antennae and wings survived).
// Counts are kept so that several images can be pooled.
#pragma once

#include <cstdint>
#include <map>
#include <string>

#include <opencv2/core.hpp>

namespace ento3d {

struct MaskMetricsOptions {
  // A boundary pixel is matched when a boundary pixel of the other mask
  // lies within this distance, in pixels.
  double boundary_tolerance_px = 2.0;
  // Mask values >= this are specimen (masks are written 255 / 0).
  int threshold = 128;

  bool Check(std::string* error) const;
};

struct MaskCounts {
  int64_t true_positive = 0;   // specimen in both
  int64_t false_positive = 0;  // specimen only in the estimate
  int64_t false_negative = 0;  // specimen only in the truth
  int64_t estimate_boundary = 0, estimate_boundary_matched = 0;
  int64_t truth_boundary = 0, truth_boundary_matched = 0;
  // Per part label (0 background excluded): true pixels, and how many of
  // them the estimate covers.
  std::map<int, int64_t> part_pixels, part_covered;

  void Add(const MaskCounts& other);
};

struct MaskScores {
  double iou = 0.0;        // TP / (TP + FP + FN); 1 when both are empty
  double precision = 0.0;  // TP / (TP + FP); NaN when the estimate is empty
  double recall = 0.0;     // TP / (TP + FN); NaN when the truth is empty
  double boundary_precision = 0.0;
  double boundary_recall = 0.0;
  double boundary_f = 0.0;
  std::map<int, double> part_recall;  // per label
  double thin_recall = 0.0;  // legs, antennae and wings together; NaN if none
};

// `estimate`, `truth`: 8-bit single-channel masks of one size. `labels`:
// empty, or the part label image (8 or 16-bit, or 32-bit signed) of that
// size. Throws Error on mismatched inputs.
MaskCounts CountMask(const cv::Mat& estimate, const cv::Mat& truth,
                     const cv::Mat& labels, const MaskMetricsOptions& options);
MaskScores ScoreMask(const MaskCounts& counts);

}  // namespace ento3d
