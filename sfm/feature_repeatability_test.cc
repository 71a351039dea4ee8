#include "sfm/feature_repeatability.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "core/error.h"

namespace ento3d {
namespace {

// Smooth random texture (noise magnified 8 times) with sharp-edged
// squares: blobs for the Hessian detector and SIFT, corners for FAST and
// Shi-Tomasi.
cv::Mat Texture(int width, int height) {
  cv::Mat coarse(height / 8, width / 8, CV_8UC1), image;
  cv::RNG(3).fill(coarse, cv::RNG::UNIFORM, 0, 256);
  cv::resize(coarse, image, cv::Size(width, height), 0, 0, cv::INTER_CUBIC);
  cv::RNG rng(4);
  for (int i = 0; i < 60; ++i) {
    const cv::Point corner(rng.uniform(0, width - 12),
                           rng.uniform(0, height - 12));
    cv::rectangle(image, corner,
                  corner + cv::Point(rng.uniform(4, 12), rng.uniform(4, 12)),
                  cv::Scalar(rng.uniform(0, 2) * 255), cv::FILLED);
  }
  return image;
}

// Where the brightest pixel of a single white dot is.
cv::Point2d DotPosition(const cv::Mat& image) {
  cv::Point best;
  cv::minMaxLoc(image, nullptr, nullptr, nullptr, &best);
  return best;
}

cv::Point2d Map(const cv::Matx33d& h, cv::Point2d p) {
  const cv::Vec3d q = h * cv::Vec3d(p.x, p.y, 1);
  return {q[0] / q[2], q[1] / q[2]};
}

TEST(ChangeImage, TheTransformMapsAPointWhereTheChangedImageShowsIt) {
  cv::Mat image(120, 160, CV_8UC1, cv::Scalar(0));
  cv::circle(image, cv::Point(50, 30), 2, cv::Scalar(255), cv::FILLED);
  cv::GaussianBlur(image, image, cv::Size(), 1.5);
  for (const auto& [change, amount] : {std::pair{ImageChange::kScale, 0.5},
                                       {ImageChange::kScale, 2.0},
                                       {ImageChange::kRotation, 30.0},
                                       {ImageChange::kBlur, 2.0}}) {
    const ChangedImage changed = ChangeImage(image, change, amount);
    const cv::Point2d expected =
        Map(changed.changed_from_original, cv::Point2d(50, 30));
    EXPECT_LT(cv::norm(DotPosition(changed.image) - expected), 1.5)
        << ImageChangeName(change) << " " << amount;
  }
}

TEST(Repeatability, AnUnchangedImageRepeatsEveryPointAndMatchesIt) {
  const cv::Mat image = Texture(320, 240);
  const ImageFeatures features = DetectFeatures(image, FeatureOptions());
  ASSERT_GT(features.keypoints.size(), 100u);
  const ChangedImage same = ChangeImage(image, ImageChange::kBlur, 0);
  const RepeatabilityScores s =
      MeasureRepeatability(features, image.size(), features, same.image.size(),
                           same.changed_from_original, RepeatabilityOptions());
  EXPECT_DOUBLE_EQ(s.repeatability, 1.0);
  EXPECT_GT(s.matching_score, 0.95);
  // The frame's rim is left out.
  EXPECT_LT(s.original_points, static_cast<int>(features.keypoints.size()));
}

TEST(Repeatability, TellsARotationInvariantDescriptorFromAnUprightOne) {
  const cv::Mat image = Texture(320, 240);
  const ChangedImage rotated = ChangeImage(image, ImageChange::kRotation, 45);
  auto scores = [&](FeatureDetector detector) {
    FeatureOptions options;
    options.detector = detector;
    return MeasureRepeatability(
        DetectFeatures(image, options), image.size(),
        DetectFeatures(rotated.image, options), rotated.image.size(),
        rotated.changed_from_original, RepeatabilityOptions());
  };
  const RepeatabilityScores sift = scores(FeatureDetector::kSift);
  const RepeatabilityScores fast = scores(FeatureDetector::kFast);
  std::printf(
      "rotation 45: SIFT repeatability %.3f matching %.3f; FAST %.3f / %.3f\n",
      sift.repeatability, sift.matching_score, fast.repeatability,
      fast.matching_score);
  // Corners are found again whatever the rotation...
  EXPECT_GT(sift.repeatability, 0.4);
  EXPECT_GT(fast.repeatability, 0.4);
  // ...but only SIFT's oriented descriptors still match them.
  EXPECT_GT(sift.matching_score, 0.3);
  EXPECT_LT(fast.matching_score, 0.5 * sift.matching_score);
}

TEST(Repeatability, RejectsBadInput) {
  EXPECT_THROW(ParseImageChange("shear"), OptionError);
  EXPECT_THROW(ChangeImage(Texture(64, 64), ImageChange::kScale, 0),
               OptionError);
  RepeatabilityOptions options;
  options.tolerance_px = 0;
  EXPECT_THROW(MeasureRepeatability({}, {64, 64}, {}, {64, 64},
                                    cv::Matx33d::eye(), options),
               OptionError);
}

}  // namespace
}  // namespace ento3d
