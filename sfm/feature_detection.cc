#include "sfm/feature_detection.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <unordered_map>

#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/objdetect.hpp>

#include "core/error.h"
#include "sfm/hessian_detector.h"
#include "sfm/vlfeat_sift.h"

namespace ento3d {
namespace {

constexpr int kHogWindow = 32;  // HOG window around each point (pixels)

std::vector<cv::KeyPoint> DetectCorners(const cv::Mat& gray,
                                        const FeatureOptions& options) {
  std::vector<cv::KeyPoint> keypoints;
  if (options.detector == FeatureDetector::kFast) {
    cv::FAST(gray, keypoints, options.fast_threshold, true);
  } else {
    std::vector<cv::Point2f> corners;
    cv::goodFeaturesToTrack(gray, corners, options.max_features,
                            options.shi_tomasi_quality,
                            options.min_distance_px);
    // goodFeaturesToTrack returns the strongest first; keep that order as
    // the response.
    for (size_t i = 0; i < corners.size(); ++i)
      keypoints.emplace_back(corners[i], 1.0f, -1.0f,
                             static_cast<float>(corners.size() - i));
  }
  for (cv::KeyPoint& kp : keypoints) {
    kp.size = static_cast<float>(options.corner_size_px);
    kp.angle = 0;  // upright: sequences keep the camera's roll
  }
  return keypoints;
}

// Keeps the strongest `max_features`, then drops any point closer than
// `min_distance` to a stronger one (FAST clusters along edges).
void KeepStrongest(int max_features, double min_distance,
                   std::vector<cv::KeyPoint>* keypoints) {
  std::sort(keypoints->begin(), keypoints->end(),
            [](const cv::KeyPoint& a, const cv::KeyPoint& b) {
              return a.response > b.response;
            });
  if (min_distance > 0) {
    const double cell = min_distance;
    std::vector<cv::KeyPoint> kept;
    std::unordered_map<long, std::vector<cv::Point2f>> cells;
    for (const cv::KeyPoint& kp : *keypoints) {
      const long cx = static_cast<long>(kp.pt.x / cell);
      const long cy = static_cast<long>(kp.pt.y / cell);
      bool near = false;
      for (long dy = -1; dy <= 1 && !near; ++dy)
        for (long dx = -1; dx <= 1 && !near; ++dx) {
          auto it = cells.find((cy + dy) * 100000 + cx + dx);
          if (it == cells.end()) continue;
          for (const cv::Point2f& p : it->second)
            if (std::hypot(p.x - kp.pt.x, p.y - kp.pt.y) < min_distance) {
              near = true;
              break;
            }
        }
      if (near) continue;
      cells[cy * 100000 + cx].push_back(kp.pt);
      kept.push_back(kp);
      if (static_cast<int>(kept.size()) >= max_features) break;
    }
    *keypoints = std::move(kept);
  }
  if (static_cast<int>(keypoints->size()) > max_features)
    keypoints->resize(max_features);
}

// keypoints[indices[0]], keypoints[indices[1]], ...
std::vector<cv::KeyPoint> KeypointsAt(
    const std::vector<cv::KeyPoint>& keypoints,
    const std::vector<int>& indices) {
  std::vector<cv::KeyPoint> out;
  out.reserve(indices.size());
  for (const int i : indices) out.push_back(keypoints[i]);
  return out;
}

// The strongest `max_features` keypoints and their descriptor rows,
// strongest first.
void KeepStrongestRows(int max_features, std::vector<cv::KeyPoint>* keypoints,
                       cv::Mat* descriptors) {
  const std::vector<int> order = KeypointOrder(
      *keypoints,
      [](const cv::KeyPoint& a, const cv::KeyPoint& b) {
        return a.response > b.response;
      },
      max_features);
  *keypoints = KeypointsAt(*keypoints, order);
  *descriptors = RowsInOrder(*descriptors, order);
}

// HOG over a 32x32 window centred on each point (image padded by
// reflection so that every window exists), one unit row per point.
cv::Mat HogDescriptors(const cv::Mat& gray,
                       const std::vector<cv::KeyPoint>& keypoints) {
  cv::HOGDescriptor hog(cv::Size(kHogWindow, kHogWindow), cv::Size(16, 16),
                        cv::Size(8, 8), cv::Size(8, 8), 9);
  const int pad = kHogWindow / 2;
  cv::Mat padded;
  cv::copyMakeBorder(gray, padded, pad, pad, pad, pad, cv::BORDER_REFLECT);
  std::vector<cv::Point> locations;
  locations.reserve(keypoints.size());
  for (const cv::KeyPoint& kp : keypoints)
    locations.emplace_back(
        std::clamp(static_cast<int>(std::lround(kp.pt.x)), 0, gray.cols - 1),
        std::clamp(static_cast<int>(std::lround(kp.pt.y)), 0, gray.rows - 1));
  std::vector<float> values;
  hog.compute(padded, values, cv::Size(), cv::Size(), locations);
  const int length = static_cast<int>(hog.getDescriptorSize());
  Require(values.size() == keypoints.size() * length, "HOG returned ",
          values.size(), " values for ", keypoints.size(), " points");
  cv::Mat rows(static_cast<int>(keypoints.size()), length, CV_32F);
  std::copy(values.begin(), values.end(), rows.ptr<float>());
  return rows;
}

void NormaliseRows(cv::Mat* rows) {
  for (int r = 0; r < rows->rows; ++r) {
    cv::Mat row = rows->row(r);
    const double norm = cv::norm(row);
    if (norm > 1e-12) row /= norm;
  }
}

// Square roots of the L1-normalised rows (non-negative histograms): unit
// length in L2.
void RootNormaliseRows(cv::Mat* rows) {
  for (int r = 0; r < rows->rows; ++r) {
    cv::Mat row = rows->row(r);
    const double sum = cv::norm(row, cv::NORM_L1);
    if (sum > 1e-12) cv::sqrt(row / sum, row);
  }
}

// Unit rows (RootSIFT when asked), HOG appended for mixed features.
void FinishDescriptors(const cv::Mat& gray, const FeatureOptions& options,
                       ImageFeatures* features) {
  if (features->keypoints.empty()) {
    features->descriptors = cv::Mat(0, 128, CV_32F);
    return;
  }
  features->descriptors.convertTo(features->descriptors, CV_32F);
  if (options.root_sift)
    RootNormaliseRows(&features->descriptors);
  else
    NormaliseRows(&features->descriptors);
  if (options.add_hog) {
    cv::Mat hog = HogDescriptors(gray, features->keypoints);
    NormaliseRows(&hog);
    hog *= options.hog_weight;
    cv::hconcat(features->descriptors, hog, features->descriptors);
    NormaliseRows(&features->descriptors);
  }
}

}  // namespace

FeatureDetector ParseFeatureDetector(const std::string& name) {
  if (name == "fast") return FeatureDetector::kFast;
  if (name == "shi-tomasi") return FeatureDetector::kShiTomasi;
  if (name == "hessian") return FeatureDetector::kHessian;
  if (name == "sift") return FeatureDetector::kSift;
  if (name == "vlfeat-sift") return FeatureDetector::kVlfeatSift;
  throw OptionError(
      StrCat("unknown feature detector '", name,
             "'; use fast, shi-tomasi, hessian, sift or vlfeat-sift"));
}

std::string FeatureDetectorName(FeatureDetector detector) {
  switch (detector) {
    case FeatureDetector::kFast:
      return "fast";
    case FeatureDetector::kShiTomasi:
      return "shi-tomasi";
    case FeatureDetector::kHessian:
      return "hessian";
    case FeatureDetector::kSift:
      return "sift";
    case FeatureDetector::kVlfeatSift:
      return "vlfeat-sift";
  }
  return "?";
}

void DescribeOptions(OptionSet<FeatureOptions>* set) {
  using O = FeatureOptions;
  set->AddChoice("detector", &O::detector,
                 {"fast", "shi-tomasi", "hessian", "sift", "vlfeat-sift"},
                 "Feature detector: fast, shi-tomasi, hessian, sift (OpenCV's) "
                 "or vlfeat-sift (COLMAP's)");
  set->Add("max-features", &O::max_features, "Most features per image")
      .AtLeast(8);
  set->Add("hog", &O::add_hog, "Append HOG descriptors (mixed features)");
  set->Add("hog-weight", &O::hog_weight,
           "Weight of the HOG part against the main descriptor (ratio)")
      .Above(0);
  set->Add("fast-threshold", &O::fast_threshold,
           "FAST segment-test intensity threshold (grey levels)")
      .Range(1, 254);
  set->Add("shi-tomasi-quality", &O::shi_tomasi_quality,
           "Shi-Tomasi quality level, relative to the strongest corner")
      .Above(0)
      .Below(1);
  set->Add("min-distance-px", &O::min_distance_px,
           "Corners closer than this are suppressed, pixels")
      .AtLeast(0);
  set->Add("hessian-threshold", &O::hessian_threshold,
           "Hessian detector threshold on the area-normalised determinant "
           "(image in [0, 1])")
      .AtLeast(0);
  set->Add("hessian-octaves", &O::hessian_octaves,
           "Octaves of the Hessian detector's box-filter scale space")
      .Range(1, 6);
  set->Add("sift-contrast-threshold", &O::sift_contrast_threshold,
           "SIFT contrast threshold (VLFeat's peak threshold is a third)")
      .Above(0)
      .Below(1);
  set->Add("border-margin", &O::border_margin_sigmas,
           "SIFT points nearer an image border than this many of their "
           "sigmas are dropped (the blur sees the padding)")
      .Range(0, 20);
  set->Add("corner-size-px", &O::corner_size_px,
           "Descriptor support diameter of corner detectors, pixels")
      .AtLeast(2);
  set->Add("root-sift", &O::root_sift,
           "RootSIFT descriptors (square roots of L1-normalised histograms, "
           "as COLMAP) instead of L2-normalised ones");
}

bool FeatureOptions::Check(std::string* error) const {
  return CheckDeclaredRanges(*this, error);
}

std::vector<int> KeypointOrder(
    const std::vector<cv::KeyPoint>& keypoints,
    const std::function<bool(const cv::KeyPoint&, const cv::KeyPoint&)>& before,
    int count) {
  std::vector<int> order(keypoints.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    return before(keypoints[a], keypoints[b]);
  });
  if (static_cast<int>(order.size()) > count) order.resize(std::max(0, count));
  return order;
}

cv::Mat RowsInOrder(const cv::Mat& rows, const std::vector<int>& order) {
  cv::Mat out(static_cast<int>(order.size()), rows.cols, rows.type());
  for (size_t i = 0; i < order.size(); ++i)
    rows.row(order[i]).copyTo(out.row(static_cast<int>(i)));
  return out;
}

namespace {

// Indices of the points at least `margin_sigmas` of their sigma (half their
// size) inside every border of an image of `size` (OpenCV's convention:
// the image spans -0.5 .. size - 0.5).
std::vector<int> InsideBorder(const std::vector<cv::KeyPoint>& keypoints,
                              const cv::Size& size, double margin_sigmas) {
  std::vector<int> inside;
  for (int i = 0; i < static_cast<int>(keypoints.size()); ++i) {
    const cv::KeyPoint& kp = keypoints[i];
    const double margin = margin_sigmas * kp.size / 2;
    const double left = kp.pt.x + 0.5, top = kp.pt.y + 0.5;
    if (left >= margin && top >= margin && size.width - left >= margin &&
        size.height - top >= margin)
      inside.push_back(i);
  }
  return inside;
}

}  // namespace

ImageFeatures DetectFeatures(const cv::Mat& image,
                             const FeatureOptions& options) {
  std::string error;
  Require<OptionError>(options.Check(&error), error);
  Require(!image.empty() && image.depth() == CV_8U,
          "feature detection needs a non-empty 8-bit image");
  cv::Mat gray = image;
  if (image.channels() == 3) cv::cvtColor(image, gray, cv::COLOR_BGR2GRAY);
  Require(gray.channels() == 1, "feature detection needs a grey or BGR image");

  ImageFeatures features;
  if (options.detector == FeatureDetector::kVlfeatSift) {
    VlfeatSiftOptions vlfeat;
    vlfeat.peak_threshold = options.sift_contrast_threshold / 3;
    DetectVlfeatSift(gray, vlfeat, &features.keypoints, &features.descriptors);
    if (options.border_margin_sigmas > 0) {
      const std::vector<int> inside = InsideBorder(
          features.keypoints, gray.size(), options.border_margin_sigmas);
      features.keypoints = KeypointsAt(features.keypoints, inside);
      features.descriptors = RowsInOrder(features.descriptors, inside);
    }
    KeepStrongestRows(options.max_features, &features.keypoints,
                      &features.descriptors);
    FinishDescriptors(gray, options, &features);
    return features;
  }
  cv::Ptr<cv::SIFT> sift = cv::SIFT::create(options.max_features, 3,
                                            options.sift_contrast_threshold);
  if (options.detector == FeatureDetector::kSift) {
    sift->detect(gray, features.keypoints);
    if (options.border_margin_sigmas > 0) {
      features.keypoints = KeypointsAt(
          features.keypoints, InsideBorder(features.keypoints, gray.size(),
                                           options.border_margin_sigmas));
    }
    KeepStrongest(options.max_features, 0.0, &features.keypoints);
    sift->compute(gray, features.keypoints, features.descriptors);
    // OpenCV's SIFT detects on the image upsampled 2x (centre-aligned:
    // upsampled pixel u is at u / 2 - 0.25) but reports u / 2, so every
    // point sits 0.25 px right of and below its blob. Uncorrected, that is a
    // principal point error: 0.03 degrees per camera at 700 px focal length
    // on a synthetic orbit (OpenCV 4.8 added enable_precise_upscale for it).
    for (cv::KeyPoint& kp : features.keypoints)
      kp.pt -= cv::Point2f(0.25f, 0.25f);
  } else {
    if (options.detector == FeatureDetector::kHessian) {
      features.keypoints = DetectHessianKeypoints(
          gray, {options.hessian_threshold, options.hessian_octaves});
    } else {
      features.keypoints = DetectCorners(gray, options);
    }
    KeepStrongest(options.max_features, options.min_distance_px,
                  &features.keypoints);
    // Gradient histograms (SIFT's descriptor) at the detector's points and
    // scales, upright.
    sift->compute(gray, features.keypoints, features.descriptors);
  }
  FinishDescriptors(gray, options, &features);
  return features;
}

}  // namespace ento3d
