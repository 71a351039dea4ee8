// How well a feature set survives a known change of an image, by the
// protocol of Mikolajczyk et al. (2005) that the mobile-phone SfM paper
// reports: the repeatability of the detector (points found again at the
// same place, over the mean number of points both images show of their
// common part) and the matching score of its descriptors (matches that
// agree with the known change, over the same mean).
#pragma once

#include <string>

#include <opencv2/core.hpp>

#include "sfm/feature_detection.h"
#include "sfm/feature_matching.h"

namespace ento3d {

enum class ImageChange { kScale, kRotation, kBlur };

// "scale", "rotation", "blur"; throws OptionError otherwise.
ImageChange ParseImageChange(const std::string& name);
std::string ImageChangeName(ImageChange change);

struct ChangedImage {
  cv::Mat image;
  // Maps a pixel of the original (OpenCV's convention) to the changed image.
  cv::Matx33d changed_from_original = cv::Matx33d::eye();
};

// The image resized by the factor `amount` (scale), rotated by `amount`
// degrees about its centre in a frame of the same size (rotation), or
// blurred by a Gaussian of sigma `amount` pixels (blur). Throws OptionError
// for a non-positive scale or a negative sigma.
ChangedImage ChangeImage(const cv::Mat& image, ImageChange change,
                         double amount);

struct RepeatabilityOptions {
  // A point is found again when one of the changed image's points lies
  // within this distance of it, measured in the original image's pixels.
  double tolerance_px = 2.0;
  // Points this close to the edge of the part both images show are left
  // out (their support is cut by the frame).
  double border_px = 8.0;
  // Descriptor matching of the matching score; a match is correct when its
  // points agree with the change within tolerance_px as well.
  MatchOptions matching;

  bool Check(std::string* error) const;
};

struct RepeatabilityScores {
  int original_points = 0;  // in the common part
  int changed_points = 0;
  int correspondences = 0;   // one-to-one, within tolerance_px
  double repeatability = 0;  // correspondences / mean of the two counts
  int matches = 0;           // descriptor matches between common points
  int correct_matches = 0;
  double matching_score = 0;  // correct matches / mean of the two counts
};

// `original` and `changed` are the features of the two images, of sizes
// `original_size` and `changed_size`. Throws OptionError for bad options.
RepeatabilityScores MeasureRepeatability(
    const ImageFeatures& original, cv::Size original_size,
    const ImageFeatures& changed, cv::Size changed_size,
    const cv::Matx33d& changed_from_original,
    const RepeatabilityOptions& options);

}  // namespace ento3d
