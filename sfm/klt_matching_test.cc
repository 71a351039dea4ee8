#include "sfm/klt_matching.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "sfm/feature_detection.h"

namespace ento3d {
namespace {

cv::Mat Texture(int width, int height, int seed) {
  cv::Mat image(height, width, CV_8UC1);
  cv::RNG(seed).fill(image, cv::RNG::UNIFORM, 0, 256);
  cv::GaussianBlur(image, image, cv::Size(0, 0), 2.0);
  cv::normalize(image, image, 0, 255, cv::NORM_MINMAX);
  return image;
}

std::vector<cv::KeyPoint> Corners(const cv::Mat& image) {
  FeatureOptions options;
  options.detector = FeatureDetector::kShiTomasi;
  options.max_features = 800;
  return DetectFeatures(image, options).keypoints;
}

TEST(KltMatching, TracksASmallMotionToTheRightPoints) {
  const cv::Mat a = Texture(320, 240, 1);
  // A shift and a slight turn, as between two frames of a video.
  cv::Mat warp = cv::getRotationMatrix2D(cv::Point2f(160, 120), 1.5, 1.01);
  warp.at<double>(0, 2) += 6.3;
  warp.at<double>(1, 2) -= 2.2;
  cv::Mat b;
  cv::warpAffine(a, b, warp, a.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
  const std::vector<cv::KeyPoint> ka = Corners(a), kb = Corners(b);
  const auto matches = MatchByTracking(a, ka, b, kb, KltMatchOptions());
  int correct = 0;
  for (const auto& [i, j] : matches) {
    const cv::Point2f p = ka[i].pt;
    const cv::Point2d expected(
        warp.at<double>(0, 0) * p.x + warp.at<double>(0, 1) * p.y +
            warp.at<double>(0, 2),
        warp.at<double>(1, 0) * p.x + warp.at<double>(1, 1) * p.y +
            warp.at<double>(1, 2));
    correct += cv::norm(expected - cv::Point2d(kb[j].pt)) < 2.5;
  }
  std::printf("%zu of %zu corners matched, %d correct\n", matches.size(),
              ka.size(), correct);
  EXPECT_GT(matches.size(), ka.size() / 3);
  EXPECT_GT(correct, 0.95 * matches.size());
}

TEST(KltMatching, FindsLittleBetweenUnrelatedImages) {
  const cv::Mat a = Texture(320, 240, 1), b = Texture(320, 240, 2);
  const std::vector<cv::KeyPoint> ka = Corners(a);
  const auto matches = MatchByTracking(a, ka, b, Corners(b), KltMatchOptions());
  std::printf("%zu of %zu corners matched\n", matches.size(), ka.size());
  EXPECT_LT(matches.size(), ka.size() / 10);
}

TEST(KltMatching, RejectsBadInput) {
  const cv::Mat a = Texture(64, 48, 1);
  KltMatchOptions options;
  options.window_px = 4;
  EXPECT_THROW(MatchByTracking(a, {}, a, {}, options), OptionError);
  options = KltMatchOptions();
  options.patch_px = 1;
  EXPECT_THROW(MatchByTracking(a, {}, a, {}, options), OptionError);
  EXPECT_THROW(
      MatchByTracking(a, {}, Texture(32, 48, 2), {}, KltMatchOptions()), Error);
}

}  // namespace
}  // namespace ento3d
