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

}  // namespace
}  // namespace ento3d
