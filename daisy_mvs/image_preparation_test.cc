#include "daisy_mvs/image_preparation.h"

#include <gtest/gtest.h>

namespace ento3d {
namespace {

// A bright bar on a dark background: filled, the background takes the bar's
// nearest values, so no gradient is left at the silhouette; the bar itself
// is unchanged.
TEST(ImagePreparation, FillBackgroundCopiesTheNearestSpecimenPixel) {
  cv::Mat gray(9, 9, CV_8U, cv::Scalar(10));
  cv::Mat mask = cv::Mat::zeros(9, 9, CV_8U);
  for (int y = 2; y <= 6; ++y) {
    for (int x = 3; x <= 5; ++x) {
      gray.at<uint8_t>(y, x) = static_cast<uint8_t>(100 + 10 * x + y);
      mask.at<uint8_t>(y, x) = 255;
    }
  }
  const cv::Mat filled = FillBackground(gray, mask);
  for (int y = 2; y <= 6; ++y) {
    for (int x = 3; x <= 5; ++x)
      EXPECT_EQ(filled.at<uint8_t>(y, x), gray.at<uint8_t>(y, x));
    EXPECT_EQ(filled.at<uint8_t>(y, 0), gray.at<uint8_t>(y, 3));  // left
    EXPECT_EQ(filled.at<uint8_t>(y, 8), gray.at<uint8_t>(y, 5));  // right
  }
  EXPECT_EQ(filled.at<uint8_t>(0, 4), gray.at<uint8_t>(2, 4));  // above
  EXPECT_EQ(filled.at<uint8_t>(8, 4), gray.at<uint8_t>(6, 4));  // below
  // The input is not modified.
  EXPECT_EQ(gray.at<uint8_t>(0, 0), 10);
}

TEST(ImagePreparation, FillBackgroundWithoutSpecimenReturnsTheImage) {
  const cv::Mat gray(5, 5, CV_8U, cv::Scalar(42));
  EXPECT_EQ(cv::countNonZero(FillBackground(gray, cv::Mat()) != gray), 0);
  EXPECT_EQ(cv::countNonZero(
                FillBackground(gray, cv::Mat::zeros(5, 5, CV_8U)) != gray),
            0);
}

// Shading removal keeps texture and removes a smooth ramp: a ramp alone
// becomes flat (about 128 away from the borders).
TEST(ImagePreparation, RemoveShadingFlattensASmoothRamp) {
  cv::Mat ramp(64, 64, CV_8U);
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x)
      ramp.at<uint8_t>(y, x) = static_cast<uint8_t>(60 + 2 * x);
  const cv::Mat flat = RemoveShading(ramp, 4.0);
  for (int x = 16; x < 48; ++x) EXPECT_NEAR(flat.at<uint8_t>(32, x), 128, 2);
  EXPECT_EQ(RemoveShading(ramp, 0).data, ramp.data);  // off: the same image
}

TEST(ImagePreparation, TexturedPixelsDropsFlatNoiseAndKeepsEdgesAndThinLines) {
  // A flat dark field with +-1 grey level of noise, a step edge and a
  // one-pixel line: only the edge's and the line's neighbourhoods remain.
  cv::Mat gray(40, 60, CV_8U, cv::Scalar(10));
  for (int y = 0; y < gray.rows; ++y)
    for (int x = 0; x < gray.cols; ++x) gray.at<uchar>(y, x) += (x + y) % 3 - 1;
  gray.colRange(40, 60).setTo(200);
  gray.row(20).colRange(0, 30).setTo(60);
  const cv::Mat all(gray.size(), CV_8U, cv::Scalar(255));
  const cv::Mat kept = TexturedPixels(gray, 2, 2.0, all);
  EXPECT_EQ(kept.at<uchar>(5, 5), 0);      // flat noise
  EXPECT_EQ(kept.at<uchar>(10, 39), 255);  // beside the edge
  EXPECT_EQ(kept.at<uchar>(20, 10), 255);  // on the thin line
  EXPECT_EQ(kept.at<uchar>(18, 10), 255);  // within the window of it
  EXPECT_EQ(kept.at<uchar>(14, 10), 0);    // beyond the window
  EXPECT_EQ(kept.at<uchar>(10, 55), 0);    // flat bright side
  // The mask still bounds it, and 0 turns the test off.
  cv::Mat half = all.clone();
  half.colRange(0, 30).setTo(0);
  EXPECT_EQ(TexturedPixels(gray, 2, 2.0, half).at<uchar>(20, 10), 0);
  EXPECT_EQ(cv::countNonZero(TexturedPixels(gray, 2, 0.0, all)),
            gray.rows * gray.cols);
}

}  // namespace
}  // namespace ento3d
