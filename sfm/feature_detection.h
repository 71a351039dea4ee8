// Feature points and descriptors for uncalibrated SfM: FAST, Shi-Tomasi
// (minimum eigenvalue) and our Hessian-determinant detector, each with a
// gradient-histogram descriptor, optionally concatenated with HOG ("mixed
// features", as the mobile-phone SfM paper combines them), OpenCV's SIFT as
// the reference, and VLFeat's SIFT (what COLMAP uses).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/option_set.h"

namespace ento3d {

enum class FeatureDetector { kFast, kShiTomasi, kHessian, kSift, kVlfeatSift };

// "fast", "shi-tomasi", "hessian", "sift" (OpenCV's), "vlfeat-sift";
// throws OptionError otherwise.
FeatureDetector ParseFeatureDetector(const std::string& name);
std::string FeatureDetectorName(FeatureDetector detector);

struct FeatureOptions {
  // Which detector finds the points.
  FeatureDetector detector = FeatureDetector::kSift;
  // Most points kept per image (strongest first). 8000, near COLMAP's
  // 8192 (docs/tuning.md: FeatureOptions::max_features).
  int max_features = 8000;
  // Append a HOG descriptor to each point's descriptor (mixed features).
  bool add_hog = false;
  // Weight of the HOG part against the main descriptor (both unit length).
  double hog_weight = 0.5;
  // FAST: segment-test intensity threshold (0-255).
  int fast_threshold = 20;
  // Shi-Tomasi: quality level relative to the strongest corner.
  double shi_tomasi_quality = 0.005;
  // Corners closer than this (pixels) are suppressed.
  double min_distance_px = 4.0;
  // Hessian: threshold on the normalised determinant response.
  double hessian_threshold = 1e-4;
  // Hessian: octaves of the box-filter scale space.
  int hessian_octaves = 4;
  // SIFT: contrast threshold (OpenCV's default 0.04 keeps few points on
  // dark, low-contrast objects). VLFeat's SIFT uses a third of it as its
  // peak threshold, which is what OpenCV's final test amounts to (COLMAP's
  // 0.02 / 3 for 0.02).
  double sift_contrast_threshold = 0.02;
  // SIFT (both): points nearer an image border than this many of their
  // scales (sigma, half the keypoint size) are dropped (0: none): the
  // detector's blur sees the border's padding there. Off: it helped no more
  // than the run-to-run spread (docs/tuning.md:
  // FeatureOptions::border_margin_sigmas).
  double border_margin_sigmas = 0.0;
  // Descriptor support diameter (pixels) for corner detectors without scale.
  double corner_size_px = 6.0;
  // RootSIFT (Arandjelovic and Zisserman 2012, as COLMAP normalises its
  // SIFT): the gradient histograms are L1-normalised and square-rooted, so
  // that L2 distance compares them as the Hellinger kernel does and a few
  // large bins (an edge) weigh less; otherwise L2-normalised. Off: worse on
  // two of three synthetic orbits (docs/tuning.md: FeatureOptions::root_sift).
  bool root_sift = false;

  bool Check(std::string* error) const;
};

// Its fields, declared once (core/option_set.h): the flags of `ento3d
// sfm` and usfm_bench.
void DescribeOptions(OptionSet<FeatureOptions>* set);

struct ImageFeatures {
  // Keypoints in OpenCV's pixel convention (centre of the top-left pixel at
  // 0, 0), strongest first; `size` is the support diameter, `response` the
  // detector score.
  std::vector<cv::KeyPoint> keypoints;
  // One CV_32F row per keypoint, unit length (L2 matching); with root_sift,
  // non-negative square roots of L1-normalised histograms.
  cv::Mat descriptors;
};

// The indices of `keypoints` sorted by `before` (ties keep their order),
// at most `count` of them: which features to keep, or to try first.
std::vector<int> KeypointOrder(
    const std::vector<cv::KeyPoint>& keypoints,
    const std::function<bool(const cv::KeyPoint&, const cv::KeyPoint&)>& before,
    int count);

// Rows `order[0]`, `order[1]`, ... of `rows`, copied into a new matrix.
cv::Mat RowsInOrder(const cv::Mat& rows, const std::vector<int>& order);

// Detects and describes features in an 8-bit image (grey or BGR). Throws
// OptionError for bad options, Error for an empty image.
ImageFeatures DetectFeatures(const cv::Mat& image,
                             const FeatureOptions& options);

}  // namespace ento3d
