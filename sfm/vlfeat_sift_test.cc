#include "sfm/vlfeat_sift.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "sfm/feature_detection.h"

namespace ento3d {
namespace {

// Elongated bright bars at random angles on grey: points with a clear
// dominant gradient direction.
cv::Mat BarImage(unsigned seed) {
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> unit(0, 1);
  cv::Mat image(300, 300, CV_8UC1, cv::Scalar(100));
  for (int i = 0; i < 60; ++i) {
    const cv::RotatedRect bar(
        cv::Point2f(40 + unit(random) * 220, 40 + unit(random) * 220),
        cv::Size2f(6 + 10 * unit(random), 3),
        static_cast<float>(unit(random) * 180));
    cv::Point2f corners[4];
    bar.points(corners);
    std::vector<cv::Point> polygon(corners, corners + 4);
    cv::fillConvexPoly(image, polygon, cv::Scalar(100 + 150 * unit(random)));
  }
  cv::GaussianBlur(image, image, cv::Size(0, 0), 1.0);
  return image;
}

// Nearest keypoint within 1.5 px of `p`, or null.
const cv::KeyPoint* Near(const std::vector<cv::KeyPoint>& keypoints,
                         const cv::Point2f& p, float size) {
  const cv::KeyPoint* best = nullptr;
  double best_distance = 1.5;
  for (const cv::KeyPoint& kp : keypoints) {
    const double d = cv::norm(kp.pt - p);
    if (d < best_distance && std::abs(kp.size / size - 1) < 0.2)
      best = &kp, best_distance = d;
  }
  return best;
}

TEST(VlfeatSiftTest, AnglesTurnWithTheImageAsOpenCvCountsThem) {
  // Rotating the image by +20 degrees (OpenCV's getRotationMatrix2D: counter
  // -clockwise on screen) adds 20 degrees to OpenCV's keypoint angles; ours
  // must count the same way for descriptors and HOG to agree.
  const cv::Mat image = BarImage(3);
  const cv::Point2f centre(149.5f, 149.5f);
  const cv::Mat warp = cv::getRotationMatrix2D(centre, 20.0, 1.0);
  cv::Mat turned;
  cv::warpAffine(image, turned, warp, image.size(), cv::INTER_CUBIC,
                 cv::BORDER_CONSTANT, cv::Scalar(100));
  std::vector<cv::KeyPoint> a, b;
  cv::Mat da, db;
  DetectVlfeatSift(image, {}, &a, &da);
  DetectVlfeatSift(turned, {}, &b, &db);
  ASSERT_GT(a.size(), 50u);
  EXPECT_EQ(da.rows, static_cast<int>(a.size()));
  EXPECT_EQ(da.cols, 128);
  int compared = 0, agreeing = 0;
  for (const cv::KeyPoint& kp : a) {
    if (cv::norm(kp.pt - centre) > 110) continue;  // away from the corners
    const cv::Point2f moved(
        warp.at<double>(0, 0) * kp.pt.x + warp.at<double>(0, 1) * kp.pt.y +
            warp.at<double>(0, 2),
        warp.at<double>(1, 0) * kp.pt.x + warp.at<double>(1, 1) * kp.pt.y +
            warp.at<double>(1, 2));
    const cv::KeyPoint* other = Near(b, moved, kp.size);
    if (!other) continue;
    ++compared;
    const double turn = std::remainder(other->angle - kp.angle - 20.0, 360.0);
    agreeing += std::abs(turn) < 5;
  }
  ASSERT_GT(compared, 30);
  // A point with two orientations pairs with either copy: most agree.
  EXPECT_GT(agreeing, 0.6 * compared);
}

TEST(VlfeatSiftTest, KeepsTheStrongestAndRejectsBadOptions) {
  const cv::Mat image = BarImage(5);
  FeatureOptions options;
  options.detector = FeatureDetector::kVlfeatSift;
  const ImageFeatures all = DetectFeatures(image, options);
  ASSERT_GT(all.keypoints.size(), 60u);
  for (size_t i = 1; i < all.keypoints.size(); ++i)
    ASSERT_GE(all.keypoints[i - 1].response, all.keypoints[i].response);
  options.max_features = 40;
  const ImageFeatures few = DetectFeatures(image, options);
  ASSERT_EQ(few.keypoints.size(), 40u);
  ASSERT_EQ(few.descriptors.rows, 40);
  for (size_t i = 0; i < 40; ++i) {
    EXPECT_EQ(few.keypoints[i].pt, all.keypoints[i].pt);
    EXPECT_NEAR(cv::norm(few.descriptors.row(static_cast<int>(i)) -
                         all.descriptors.row(static_cast<int>(i))),
                0.0, 1e-6);
  }

  std::vector<cv::KeyPoint> keypoints;
  cv::Mat descriptors;
  VlfeatSiftOptions bad;
  bad.max_orientations = 0;
  EXPECT_THROW(DetectVlfeatSift(image, bad, &keypoints, &descriptors),
               OptionError);
  bad = {};
  bad.octaves = 0;
  EXPECT_THROW(DetectVlfeatSift(image, bad, &keypoints, &descriptors),
               OptionError);
  cv::Mat colour;
  cv::cvtColor(image, colour, cv::COLOR_GRAY2BGR);
  EXPECT_THROW(DetectVlfeatSift(colour, {}, &keypoints, &descriptors), Error);
}

}  // namespace
}  // namespace ento3d
