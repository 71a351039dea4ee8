#include "sfm/feature_detection.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "sfm/feature_matching.h"
#include "sfm/hessian_detector.h"

namespace ento3d {
namespace {

// Random blobs of several sizes on a mid-grey background: corners and
// blobs at many scales.
cv::Mat TexturedImage(int width, int height, unsigned seed) {
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> unit(0, 1);
  cv::Mat image(height, width, CV_8UC1, cv::Scalar(128));
  for (int i = 0; i < 400; ++i) {
    const cv::Point centre(unit(random) * width, unit(random) * height);
    const int radius = 2 + static_cast<int>(unit(random) * 14);
    const int value = static_cast<int>(unit(random) * 255);
    if (i % 2)
      cv::circle(image, centre, radius, cv::Scalar(value), cv::FILLED);
    else
      cv::rectangle(image, centre, centre + cv::Point(radius, radius * 2),
                    cv::Scalar(value), cv::FILLED);
  }
  cv::GaussianBlur(image, image, cv::Size(0, 0), 1.0);
  return image;
}

struct WarpCase {
  FeatureDetector detector;
  bool hog;
  double angle_deg;
  double scale;
};

// Fraction of matches that agree with the known warp within 3 pixels.
double CorrectFraction(const ImageFeatures& a, const ImageFeatures& b,
                       const std::vector<std::pair<int, int>>& matches,
                       const cv::Mat& warp, int* correct) {
  *correct = 0;
  for (const auto& [i, j] : matches) {
    const cv::Point2f p = a.keypoints[i].pt;
    const cv::Point2f expected(
        warp.at<double>(0, 0) * p.x + warp.at<double>(0, 1) * p.y +
            warp.at<double>(0, 2),
        warp.at<double>(1, 0) * p.x + warp.at<double>(1, 1) * p.y +
            warp.at<double>(1, 2));
    *correct += cv::norm(expected - b.keypoints[j].pt) < 3.0;
  }
  return matches.empty() ? 0.0 : static_cast<double>(*correct) / matches.size();
}

class WarpedMatchTest : public ::testing::TestWithParam<WarpCase> {};

TEST_P(WarpedMatchTest, MatchesAgreeWithTheKnownWarp) {
  const WarpCase c = GetParam();
  const cv::Mat image = TexturedImage(480, 360, 7);
  cv::Mat warp =
      cv::getRotationMatrix2D(cv::Point2f(240, 180), c.angle_deg, c.scale);
  warp.at<double>(0, 2) += 7.0;
  warp.at<double>(1, 2) -= 4.0;
  cv::Mat warped;
  cv::warpAffine(image, warped, warp, image.size(), cv::INTER_LINEAR,
                 cv::BORDER_CONSTANT, cv::Scalar(128));
  FeatureOptions options;
  options.detector = c.detector;
  options.add_hog = c.hog;
  options.max_features = 1500;
  const ImageFeatures a = DetectFeatures(image, options);
  const ImageFeatures b = DetectFeatures(warped, options);
  ASSERT_GT(a.keypoints.size(), 100u) << FeatureDetectorName(c.detector);
  ASSERT_EQ(a.descriptors.rows, static_cast<int>(a.keypoints.size()));
  if (c.hog) {
    EXPECT_GT(a.descriptors.cols, 128);
  }
  const auto matches = MatchDescriptors(a.descriptors, b.descriptors, {});
  int correct = 0;
  const double fraction = CorrectFraction(a, b, matches, warp, &correct);
  EXPECT_GT(correct, 50) << FeatureDetectorName(c.detector);
  EXPECT_GT(fraction, 0.8) << FeatureDetectorName(c.detector);

  // A fundamental-matrix RANSAC keeps the correct matches.
  std::vector<Eigen::Vector2d> pa, pb;
  for (const auto& kp : a.keypoints) pa.emplace_back(kp.pt.x, kp.pt.y);
  for (const auto& kp : b.keypoints) pb.emplace_back(kp.pt.x, kp.pt.y);
  VerifyOptions verify;
  verify.model = VerificationModel::kFundamental;
  const VerifiedPair verified = VerifyMatches(pa, pb, matches, 500, verify);
  EXPECT_TRUE(verified.verified);
  int verified_correct = 0;
  EXPECT_GT(CorrectFraction(a, b, verified.inliers, warp, &verified_correct),
            fraction - 1e-9);
}

// The corner detectors and ours describe upright points: a shift and a
// scale change; SIFT (orientation-invariant) also a rotation.
INSTANTIATE_TEST_SUITE_P(
    Detectors, WarpedMatchTest,
    ::testing::Values(WarpCase{FeatureDetector::kFast, false, 0, 1.0},
                      WarpCase{FeatureDetector::kShiTomasi, false, 0, 1.0},
                      WarpCase{FeatureDetector::kShiTomasi, true, 0, 1.0},
                      WarpCase{FeatureDetector::kHessian, false, 3, 1.15},
                      WarpCase{FeatureDetector::kHessian, true, 0, 1.15},
                      WarpCase{FeatureDetector::kSift, false, 30, 1.2},
                      WarpCase{FeatureDetector::kVlfeatSift, false, 30, 1.2}));

TEST(HessianDetectorTest, FindsBlobsAtTheirScale) {
  cv::Mat image(200, 400, CV_8UC1, cv::Scalar(0));
  cv::circle(image, cv::Point(100, 100), 4, cv::Scalar(255), cv::FILLED);
  cv::circle(image, cv::Point(280, 100), 12, cv::Scalar(255), cv::FILLED);
  cv::GaussianBlur(image, image, cv::Size(0, 0), 1.0);
  const auto keypoints = DetectHessianKeypoints(image, {1e-3, 4});
  const cv::KeyPoint* small = nullptr;
  const cv::KeyPoint* large = nullptr;
  for (const auto& kp : keypoints) {
    if (cv::norm(kp.pt - cv::Point2f(100, 100)) < 2 &&
        (!small || kp.response > small->response))
      small = &kp;
    if (cv::norm(kp.pt - cv::Point2f(280, 100)) < 3 &&
        (!large || kp.response > large->response))
      large = &kp;
  }
  ASSERT_NE(small, nullptr);
  ASSERT_NE(large, nullptr);
  EXPECT_GT(large->size, 1.8 * small->size);
}

class SiftBlobTest : public ::testing::TestWithParam<FeatureDetector> {};

TEST_P(SiftBlobTest, PointsSitOnTheirBlobs) {
  // Gaussian blobs at known sub-pixel centres (OpenCV convention: pixel
  // centres at integers). Unbiased points land on them on average.
  cv::Mat image(240, 320, CV_32F, cv::Scalar(0.2));
  std::vector<cv::Point2d> centres;
  for (int row = 0; row < 5; ++row)
    for (int col = 0; col < 7; ++col)
      centres.emplace_back(30 + 40 * col + 0.13 * col,
                           30 + 45 * row + 0.19 * row);
  for (int y = 0; y < image.rows; ++y)
    for (int x = 0; x < image.cols; ++x)
      for (const cv::Point2d& c : centres) {
        const double d2 = (x - c.x) * (x - c.x) + (y - c.y) * (y - c.y);
        image.at<float>(y, x) += static_cast<float>(0.7 * std::exp(-d2 / 18.0));
      }
  cv::Mat image8;
  image.convertTo(image8, CV_8U, 255.0);
  FeatureOptions options;
  options.detector = GetParam();
  const ImageFeatures features = DetectFeatures(image8, options);
  cv::Point2d mean_offset(0, 0);
  int found = 0;
  for (const cv::Point2d& c : centres) {
    double best = 1e9;
    cv::Point2d offset;
    for (const cv::KeyPoint& kp : features.keypoints) {
      const cv::Point2d d(kp.pt.x - c.x, kp.pt.y - c.y);
      if (std::hypot(d.x, d.y) < best) best = std::hypot(d.x, d.y), offset = d;
    }
    if (best > 1.0) continue;
    mean_offset += offset;
    ++found;
  }
  ASSERT_GT(found, 30);
  mean_offset /= found;
  // OpenCV alone reports them 0.25 px off in x and y.
  EXPECT_NEAR(mean_offset.x, 0.0, 0.06);
  EXPECT_NEAR(mean_offset.y, 0.0, 0.06);
}

INSTANTIATE_TEST_SUITE_P(BothSifts, SiftBlobTest,
                         ::testing::Values(FeatureDetector::kSift,
                                           FeatureDetector::kVlfeatSift));

TEST(FeatureDetectionTest, RootSiftIsTheSquareRootOfTheL1NormalisedHistogram) {
  const cv::Mat image = TexturedImage(240, 180, 3);
  FeatureOptions rooted;
  rooted.root_sift = true;
  const ImageFeatures l2 = DetectFeatures(image, FeatureOptions{});
  const ImageFeatures root = DetectFeatures(image, rooted);
  ASSERT_GT(l2.keypoints.size(), 50u);
  ASSERT_EQ(root.descriptors.size(), l2.descriptors.size());
  double largest_difference = 0;
  for (int r = 0; r < l2.descriptors.rows; ++r) {
    const cv::Mat a = l2.descriptors.row(r), b = root.descriptors.row(r);
    EXPECT_NEAR(cv::norm(a), 1.0, 1e-5);
    EXPECT_NEAR(cv::norm(b), 1.0, 1e-5);
    const double sum = cv::norm(a, cv::NORM_L1);
    for (int c = 0; c < a.cols; ++c) {
      ASSERT_GE(b.at<float>(0, c), 0.0f);
      EXPECT_NEAR(b.at<float>(0, c), std::sqrt(a.at<float>(0, c) / sum), 1e-5);
      largest_difference =
          std::max(largest_difference,
                   double(std::abs(a.at<float>(0, c) - b.at<float>(0, c))));
    }
  }
  EXPECT_GT(largest_difference, 0.05);  // not the same descriptor
}

TEST(FeatureDetectionTest, RejectsBadInput) {
  FeatureOptions options;
  EXPECT_THROW(DetectFeatures(cv::Mat(), options), Error);
  options.max_features = 2;
  EXPECT_THROW(DetectFeatures(TexturedImage(64, 64, 1), options), OptionError);
  EXPECT_THROW(ParseFeatureDetector("surf"), OptionError);
  EXPECT_EQ(ParseFeatureDetector("hessian"), FeatureDetector::kHessian);
  EXPECT_EQ(ParseFeatureDetector("vlfeat-sift"), FeatureDetector::kVlfeatSift);
  EXPECT_EQ(FeatureDetectorName(FeatureDetector::kVlfeatSift), "vlfeat-sift");
}

// With a border margin, no SIFT point lies nearer a border than that many
// of its sigmas (half its size); without one, some do: the blobs reach the
// image's edges.
TEST(FeatureDetectionTest, BorderMarginKeepsPointsAwayFromTheEdges) {
  const cv::Mat image = TexturedImage(200, 160, 5);
  for (const FeatureDetector detector :
       {FeatureDetector::kSift, FeatureDetector::kVlfeatSift}) {
    FeatureOptions options;
    options.detector = detector;
    // Distance to the nearest border in sigmas (OpenCV's convention: the
    // image spans -0.5 .. size - 0.5).
    auto nearest_in_sigmas = [&](const ImageFeatures& features) {
      double nearest = HUGE_VAL;
      for (const cv::KeyPoint& kp : features.keypoints) {
        const double x = kp.pt.x + 0.5, y = kp.pt.y + 0.5;
        const double d = std::min({x, y, image.cols - x, image.rows - y});
        nearest = std::min(nearest, d / (kp.size / 2));
      }
      return nearest;
    };
    const ImageFeatures all = DetectFeatures(image, options);
    options.border_margin_sigmas = 3;
    const ImageFeatures inside = DetectFeatures(image, options);
    const std::string name = FeatureDetectorName(detector);
    EXPECT_LT(nearest_in_sigmas(all), 2.5) << name;
    // 0.3 sigma of slack: OpenCV's points are moved by 0.25 px afterwards.
    EXPECT_GE(nearest_in_sigmas(inside), 2.7) << name;
    EXPECT_LT(inside.keypoints.size(), all.keypoints.size()) << name;
    EXPECT_GT(inside.keypoints.size(), all.keypoints.size() / 2) << name;
    EXPECT_EQ(inside.descriptors.rows,
              static_cast<int>(inside.keypoints.size()));
  }
  FeatureOptions bad;
  bad.border_margin_sigmas = -1;
  EXPECT_THROW(DetectFeatures(image, bad), OptionError);
}

TEST(FeatureMatchingTest, RatioTestDropsAmbiguousMatches) {
  // b holds two copies of a's first row: a's row 0 has no clear nearest
  // neighbour (ratio test fails), a's row 1 matches b's row 2.
  cv::Mat a = (cv::Mat_<float>(2, 2) << 1, 0, 0, 1);
  cv::Mat b = (cv::Mat_<float>(3, 2) << 1, 0, 1, 0, 0, 1);
  const auto matches = MatchDescriptors(a, b, {});
  ASSERT_EQ(matches.size(), 1u);
  EXPECT_EQ(matches[0], std::make_pair(1, 2));
}

TEST(FeatureMatchingTest, MaxDistanceDropsFarMatches) {
  // a's row 0 is 0.2 from b's row 0, a's row 1 is 0.8 from b's row 1; both
  // pass the ratio test, only the near one a 0.5 distance limit.
  const float c = std::cos(0.2f), s = std::sin(0.2f);  // |(1,0)-(c,s)| ~ 0.2
  const float c8 = std::cos(0.8270f), s8 = std::sin(0.8270f);  // ~ 0.8
  cv::Mat a = (cv::Mat_<float>(2, 2) << 1, 0, 0, 1);
  cv::Mat b = (cv::Mat_<float>(2, 2) << c, s, -s8, c8);
  EXPECT_EQ(MatchDescriptors(a, b, {}).size(), 2u);
  MatchOptions options;
  options.max_distance = 0.5;
  const auto matches = MatchDescriptors(a, b, options);
  ASSERT_EQ(matches.size(), 1u);
  EXPECT_EQ(matches[0], std::make_pair(0, 0));
  options.max_distance = -1;
  EXPECT_THROW(MatchDescriptors(a, b, options), OptionError);
}

TEST(FeatureMatchingTest, ShuffledRansacKeepsTheInliersInTheirOrder) {
  // 150 points seen from two cameras 1 unit apart; every fifth point is
  // moved 20 px off its epipolar line in b. Any seed must find the same
  // inliers, and report them as the given matches, in the given order.
  std::mt19937 random(3);
  std::uniform_real_distribution<double> unit(-1, 1);
  std::vector<Eigen::Vector2d> a, b;
  for (int i = 0; i < 150; ++i) {
    const Eigen::Vector3d x(unit(random), unit(random), 6 + unit(random));
    a.push_back(x.head<2>() / x.z());
    b.push_back(Eigen::Vector2d(x.x() - 1, x.y()) / x.z() +
                Eigen::Vector2d(0, i % 5 ? 0.0 : 0.02));
  }
  std::vector<std::pair<int, int>> matches;
  for (int i = 0; i < 150; ++i) matches.emplace_back(i, i);
  VerifyOptions options;
  for (const unsigned seed : {0u, 1u, 9u}) {
    options.ransac_seed = seed;
    const VerifiedPair pair = VerifyMatches(a, b, matches, 1000.0, options);
    ASSERT_TRUE(pair.verified) << "seed " << seed;
    EXPECT_EQ(pair.inliers.size(), 120u) << "seed " << seed;
    for (size_t k = 0; k < pair.inliers.size(); ++k) {
      EXPECT_NE(pair.inliers[k].first % 5, 0) << "seed " << seed;
      if (k > 0) {
        EXPECT_LT(pair.inliers[k - 1].first, pair.inliers[k].first);
      }
    }
  }
}

}  // namespace
}  // namespace ento3d
