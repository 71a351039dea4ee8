#include "synth/image_metrics.h"

#include <cmath>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "core/error.h"

namespace ento3d {
namespace {

cv::Mat Texture(int type) {
  cv::Mat image(64, 80, type);
  cv::randu(image, cv::Scalar::all(20), cv::Scalar::all(230));
  cv::GaussianBlur(image, image, {5, 5}, 1.0);
  return image;
}

TEST(CompareImages, ConstantOffsetOfOneGreyLevelIs48Decibels) {
  const cv::Mat truth = Texture(CV_8UC3);
  const cv::Mat estimate = truth + cv::Scalar::all(1);
  const ImageScores s =
      CompareImages(estimate, truth, {}, ImageMetricsOptions{});
  EXPECT_NEAR(s.mse, 1.0, 1e-12);
  EXPECT_NEAR(s.psnr_db, 20.0 * std::log10(255.0), 1e-9);
  EXPECT_NEAR(s.psnr_db, 48.1308, 1e-4);
  EXPECT_EQ(s.pixels, truth.total());
  ImageMetricsOptions luminance;
  luminance.luminance = true;
  EXPECT_NEAR(CompareImages(estimate, truth, {}, luminance).psnr_db, 48.1308,
              1e-3);
}

TEST(CompareImages, KnownNoiseGivesItsPsnr) {
  // +-4 grey levels in a checkerboard: MSE 16, PSNR 10 log10(255^2 / 16).
  const cv::Mat truth(32, 32, CV_8UC1, cv::Scalar(100));
  cv::Mat estimate = truth.clone();
  for (int r = 0; r < 32; ++r)
    for (int c = 0; c < 32; ++c)
      estimate.at<uchar>(r, c) += (r + c) % 2 ? 4 : -4;
  const ImageScores s =
      CompareImages(estimate, truth, {}, ImageMetricsOptions{});
  EXPECT_NEAR(s.psnr_db, 10.0 * std::log10(255.0 * 255.0 / 16.0), 1e-9);
  EXPECT_LT(s.ssim, 1.0);
}

TEST(CompareImages, IdenticalImagesHaveSsimOneAndInfinitePsnr) {
  const cv::Mat truth = Texture(CV_8UC3);
  const ImageScores s = CompareImages(truth, truth, {}, ImageMetricsOptions{});
  EXPECT_NEAR(s.ssim, 1.0, 1e-12);
  EXPECT_TRUE(std::isinf(s.psnr_db));
  cv::Mat noisy = truth.clone();
  cv::Mat noise(truth.size(), CV_8UC3);
  cv::randu(noise, cv::Scalar::all(0), cv::Scalar::all(40));
  noisy += noise;
  const double ssim =
      CompareImages(noisy, truth, {}, ImageMetricsOptions{}).ssim;
  EXPECT_LT(ssim, 0.95);
  EXPECT_GT(ssim, 0.0);
}

TEST(CompareImages, MaskLimitsTheScoredPixels) {
  const cv::Mat truth = Texture(CV_8UC1);
  cv::Mat estimate = truth.clone();
  estimate.colRange(40, 80).setTo(0);  // wrong outside the mask only
  cv::Mat mask = cv::Mat::zeros(truth.size(), CV_8UC1);
  mask.colRange(0, 40).setTo(255);
  const ImageScores s =
      CompareImages(estimate, truth, mask, ImageMetricsOptions{});
  EXPECT_TRUE(std::isinf(s.psnr_db));
  EXPECT_EQ(s.pixels, 64u * 40u);
  EXPECT_TRUE(std::isfinite(
      CompareImages(estimate, truth, {}, ImageMetricsOptions{}).psnr_db));
}

TEST(CompareImages, RejectsMismatchedInputs) {
  const cv::Mat truth = Texture(CV_8UC3);
  EXPECT_THROW(CompareImages(truth.colRange(0, 10).clone(), truth, {},
                             ImageMetricsOptions{}),
               Error);
  cv::Mat gray;
  cv::cvtColor(truth, gray, cv::COLOR_BGR2GRAY);
  EXPECT_THROW(CompareImages(gray, truth, {}, ImageMetricsOptions{}), Error);
  EXPECT_THROW(
      CompareImages(truth, truth, cv::Mat::zeros(truth.size(), CV_8UC1),
                    ImageMetricsOptions{}),
      Error);
  ImageMetricsOptions even;
  even.ssim_window = 10;
  EXPECT_THROW(CompareImages(truth, truth, {}, even), OptionError);
}

}  // namespace
}  // namespace ento3d
