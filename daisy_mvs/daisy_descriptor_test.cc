#include "daisy_mvs/daisy_descriptor.h"

#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "daisy_mvs/daisy_reference.h"
#include "daisy_mvs/descriptor_distance.h"

namespace ento3d {
namespace {

// A deterministic texture with structure at several scales.
cv::Mat Texture(int width, int height, unsigned seed = 7) {
  cv::Mat noise(height, width, CV_32F);
  cv::RNG rng(seed);
  rng.fill(noise, cv::RNG::UNIFORM, 0.0, 255.0);
  cv::Mat coarse;
  cv::GaussianBlur(noise, coarse, cv::Size(0, 0), 3.0);
  cv::Mat image = 0.5 * noise + 2.0 * (coarse - 127.0) + 100.0;
  cv::Mat gray;
  image.convertTo(gray, CV_8U);
  return gray;
}

std::vector<float> Fast(const cv::Mat& gray, int x, int y,
                        const DaisyOptions& options) {
  const DaisyLayers layers(
      gray,
      cv::Rect(x - options.radius, y - options.radius, 2 * options.radius + 1,
               2 * options.radius + 1),
      options);
  std::vector<float> d(options.DescriptorSize());
  ComputeDaisyDescriptor(layers, DaisyGrid(options), options, x, y, d.data());
  return d;
}

TEST(DaisyOptions, DefaultsArePaperValues) {
  const DaisyOptions options;
  EXPECT_EQ(options.DescriptorSize(), 200);
  EXPECT_DOUBLE_EQ(options.RingRadius(3), 15.0);
  EXPECT_DOUBLE_EQ(options.RingSigma(1), 2.5);
  std::string error;
  EXPECT_TRUE(options.Check(&error));
  DaisyOptions bad;
  bad.rings = 0;
  EXPECT_FALSE(bad.Check(&error));
  EXPECT_EQ(error, "rings = 0: must be >= 1");
}

TEST(DaisyGrid, RingsAreRoundedCircles) {
  const std::vector<DaisyGridPoint> grid = DaisyGrid(DaisyOptions{});
  ASSERT_EQ(grid.size(), 25u);
  EXPECT_EQ(grid[0].dx, 0);
  EXPECT_EQ(grid[1].dx, 5);  // ring 1, angle 0
  EXPECT_EQ(grid[3].dy, 5);  // ring 1, angle 90 (image y down)
  EXPECT_EQ(grid[2].dx, 4);  // 5 cos 45 = 3.54 -> 4
  EXPECT_EQ(grid[17].dx, 15);
  EXPECT_EQ(grid[17].level, 2);
}

TEST(DaisyDescriptor, FlatImageGivesZeros) {
  const cv::Mat flat(80, 80, CV_8U, cv::Scalar(120));
  for (float v : Fast(flat, 40, 40, DaisyOptions{})) EXPECT_EQ(v, 0.0f);
}

TEST(DaisyDescriptor, HorizontalRampByHand) {
  // I = 2x: the gradient is (2, 0) everywhere away from the borders, so
  // every histogram is max(0, cos(2*pi*o/8)) normalised:
  // [1, c, 0, 0, 0, 0, 0, c] / sqrt(2), c = cos 45.
  cv::Mat ramp(80, 80, CV_32F);
  for (int r = 0; r < 80; ++r) {
    for (int c = 0; c < 80; ++c) ramp.at<float>(r, c) = 2.0f * c;
  }
  const std::vector<float> d = Fast(ramp, 40, 40, DaisyOptions{});
  const float expected[8] = {0.70710678f, 0.5f, 0, 0, 0, 0, 0, 0.5f};
  for (int k = 0; k < 25; ++k) {
    for (int o = 0; o < 8; ++o)
      EXPECT_NEAR(d[k * 8 + o], expected[o], 1e-5) << k << "," << o;
  }
}

TEST(DaisyDescriptor, VerticalRampPeaksAtNinetyDegrees) {
  cv::Mat ramp(80, 80, CV_32F);
  for (int r = 0; r < 80; ++r) {
    for (int c = 0; c < 80; ++c) ramp.at<float>(r, c) = 3.0f * r;
  }
  const std::vector<float> d = Fast(ramp, 40, 40, DaisyOptions{});
  EXPECT_NEAR(d[2], 0.70710678f, 1e-5);  // orientation 2 = +y (down)
  EXPECT_NEAR(d[6], 0.0f, 1e-6);         // orientation 6 = -y
}

TEST(DaisyDescriptor, FastMatchesReferenceDefinition) {
  const cv::Mat gray = Texture(72, 64);
  DaisyOptions options;
  // Interior pixels and pixels whose support crosses every border.
  const std::vector<cv::Point> pixels = {
      {36, 32}, {3, 2}, {70, 60}, {0, 63}, {50, 10}};
  for (const cv::Point& p : pixels) {
    const std::vector<float> fast = Fast(gray, p.x, p.y, options);
    const std::vector<float> reference =
        ReferenceDaisyDescriptor(gray, p.x, p.y, options);
    ASSERT_EQ(fast.size(), reference.size());
    double worst = 0;
    for (size_t i = 0; i < fast.size(); ++i)
      worst = std::max(worst, double(std::abs(fast[i] - reference[i])));
    EXPECT_LT(worst, 1e-4) << "at " << p;
  }
}

TEST(DaisyDescriptor, ReferenceAgreementHoldsForOtherParameters) {
  const cv::Mat gray = Texture(48, 40, 3);
  DaisyOptions options;
  options.radius = 8;
  options.rings = 2;
  options.ring_samples = 6;
  options.orientations = 4;
  options.pre_smoothing_sigma = 0.0;
  const std::vector<float> fast = Fast(gray, 20, 18, options);
  const std::vector<float> reference =
      ReferenceDaisyDescriptor(gray, 20, 18, options);
  ASSERT_EQ(fast.size(), 52u);
  for (size_t i = 0; i < fast.size(); ++i)
    EXPECT_NEAR(fast[i], reference[i], 1e-4);
}

TEST(DenseDaisy, TilingDoesNotChangeDescriptors) {
  const cv::Mat gray = Texture(150, 110);
  DaisyOptions small_tiles;
  small_tiles.tile_size = 16;
  DaisyOptions one_tile;
  one_tile.tile_size = 512;
  const cv::Rect roi(0, 0, 150, 110);
  const DenseDaisy a = ComputeDenseDaisy(gray, cv::Mat(), roi, small_tiles);
  const DenseDaisy b = ComputeDenseDaisy(gray, cv::Mat(), roi, one_tile);
  ASSERT_EQ(a.count, b.count);
  EXPECT_TRUE(std::equal(
      a.data.get(), a.data.get() + a.count * a.descriptor_size, b.data.get()));
  EXPECT_EQ(cv::countNonZero(a.index >= 0), 150 * 110);
}

TEST(DenseDaisy, QuantisationIsWithinHalfAStep) {
  const cv::Mat gray = Texture(90, 90);
  const DaisyOptions options;
  const DenseDaisy dense =
      ComputeDenseDaisy(gray, cv::Mat(), cv::Rect(30, 30, 20, 20), options);
  const std::vector<float> exact = Fast(gray, 41, 37, options);
  const uint8_t* q = dense.At(41, 37);
  for (int i = 0; i < options.DescriptorSize(); ++i) {
    EXPECT_LE(std::abs(q[i] / 255.0f - exact[i]), 0.5f / 255.0f + 1e-6f);
  }
}

TEST(DenseDaisy, OnlyMaskedPixelsAreComputed) {
  const cv::Mat gray = Texture(100, 100);
  cv::Mat mask = cv::Mat::zeros(100, 100, CV_8U);
  cv::circle(mask, cv::Point(50, 50), 20, cv::Scalar(255), -1);
  const DenseDaisy dense =
      ComputeDenseDaisy(gray, mask, cv::Rect(0, 0, 100, 100), DaisyOptions{});
  EXPECT_EQ(cv::countNonZero(dense.index >= 0), cv::countNonZero(mask));
  // Only the disc's descriptors are stored, not the whole box's.
  EXPECT_EQ(dense.count, static_cast<size_t>(cv::countNonZero(mask)));
  EXPECT_TRUE(dense.Contains(50, 50));
  EXPECT_FALSE(dense.Contains(5, 5));
  EXPECT_FALSE(dense.Contains(500, 5));
  EXPECT_THROW(ComputeDenseDaisy(gray, cv::Mat::zeros(10, 10, CV_8U),
                                 cv::Rect(0, 0, 5, 5), DaisyOptions{}),
               Error);
}

TEST(DenseDaisy, DescriptorsFollowTheTexture) {
  // A translated image has the same descriptors at translated pixels, and
  // different pixels have clearly different descriptors.
  const cv::Mat gray = Texture(140, 120);
  const cv::Mat shifted = gray(cv::Rect(7, 5, 120, 100)).clone();
  const DaisyOptions options;
  const DenseDaisy a =
      ComputeDenseDaisy(gray, cv::Mat(), cv::Rect(40, 40, 40, 30), options);
  const DenseDaisy b =
      ComputeDenseDaisy(shifted, cv::Mat(), cv::Rect(33, 35, 40, 30), options);
  const int same = DaisyDistanceSquared(a.At(60, 55), b.At(53, 50),
                                        options.DescriptorSize());
  const int other = DaisyDistanceSquared(a.At(60, 55), b.At(60, 55),
                                         options.DescriptorSize());
  EXPECT_EQ(same, 0);
  EXPECT_GT(other, 20000);  // squared distance > 0.3 of a maximum of 50
}

}  // namespace
}  // namespace ento3d
