#include "daisy_mvs/thin_part_depth.h"

#include <gtest/gtest.h>

#include <cmath>

namespace ento3d {
namespace {

constexpr double kFocal = 1000.0, kDepth = 100.0;
constexpr double kFootprint = kDepth / kFocal;  // mm per pixel

// A 100 x 100 view whose mask holds a horizontal bar 7 px high (rows 40-46,
// half-width 3.5 px about row 43) and a 21 px high block (rows 60-80), and
// a map of constant depth at stride 1.
struct Scene {
  MvsView view;
  ViewDepth depth;
};

Scene MakeScene() {
  Scene scene;
  scene.view.camera =
      Camera::FromFocalLength(CameraModelId::kPinhole, kFocal, 100, 100);
  scene.view.mask = cv::Mat::zeros(100, 100, CV_8U);
  scene.view.mask.rowRange(40, 47).setTo(255);
  scene.view.mask.rowRange(60, 81).setTo(255);
  scene.depth.depth = cv::Mat(100, 100, CV_32F, cv::Scalar(kDepth));
  return scene;
}

double InFrontPx(const Scene& scene, int x, int y) {
  return (kDepth - scene.depth.depth.at<float>(y, x)) / kFootprint;
}

TEST(ThinPartDepth, ABarMovesToItsRoundSurfaceAndAWidePartStays) {
  Scene scene = MakeScene();
  const ThinPartStats stats = MoveThinPartDepthsToTheSurface(
      scene.view, TubeOffsetsPx(scene.view, 4.0, scene.depth), &scene.depth);
  // Centre line: a full radius in front of the axis.
  EXPECT_NEAR(InFrontPx(scene, 50, 43), 3.5, 1e-3);
  // One pixel off the centre line, and the silhouette's pixels (3 px off):
  // sqrt(3.5^2 - x^2).
  EXPECT_NEAR(InFrontPx(scene, 50, 42), std::sqrt(3.5 * 3.5 - 1.0), 1e-3);
  EXPECT_NEAR(InFrontPx(scene, 50, 44), std::sqrt(3.5 * 3.5 - 1.0), 1e-3);
  EXPECT_NEAR(InFrontPx(scene, 50, 40), std::sqrt(3.5 * 3.5 - 9.0), 1e-3);
  EXPECT_NEAR(InFrontPx(scene, 50, 46), std::sqrt(3.5 * 3.5 - 9.0), 1e-3);
  // The 21 px block is wider than 4 px either side of its centre: unchanged,
  // its silhouette pixels included.
  for (int y = 60; y <= 80; ++y) EXPECT_EQ(InFrontPx(scene, 50, y), 0.0) << y;
  // Background pixels carry depths too here; they are never moved.
  EXPECT_EQ(InFrontPx(scene, 50, 20), 0.0);
  EXPECT_EQ(stats.corrected, 7 * 100);
}

TEST(ThinPartDepth, SamplesMarkTheBarAndStridedMaps) {
  Scene scene = MakeScene();
  const cv::Mat thin =
      ThinPartSamples(TubeOffsetsPx(scene.view, 4.0, scene.depth));
  ASSERT_EQ(thin.size(), scene.depth.depth.size());
  EXPECT_EQ(thin.at<uint8_t>(43, 50), 255);  // the bar
  EXPECT_EQ(thin.at<uint8_t>(40, 50), 255);  // its silhouette row
  EXPECT_EQ(thin.at<uint8_t>(70, 50), 0);    // the wide block
  EXPECT_EQ(thin.at<uint8_t>(20, 50), 0);    // background
  EXPECT_EQ(cv::countNonZero(thin), 7 * 100);
  // A sample without a depth is not marked (nothing to move).
  scene.depth.depth.at<float>(43, 50) = 0.0f;
  EXPECT_EQ(ThinPartSamples(TubeOffsetsPx(scene.view, 4.0, scene.depth))
                .at<uint8_t>(43, 50),
            0);
  EXPECT_TRUE(
      ThinPartSamples(TubeOffsetsPx(scene.view, 0.0, scene.depth)).empty());

  Scene off = MakeScene();
  EXPECT_EQ(MoveThinPartDepthsToTheSurface(
                off.view, TubeOffsetsPx(off.view, 0.0, off.depth), &off.depth)
                .corrected,
            0);
  // A bar wider than the limit (3.5 > 3) is left alone.
  EXPECT_EQ(MoveThinPartDepthsToTheSurface(
                off.view, TubeOffsetsPx(off.view, 3.0, off.depth), &off.depth)
                .corrected,
            0);

  // Stride 2: map pixel (c, r) is image pixel (2c, 2r); row 43 is not on
  // the grid, row 42 (r = 21) is one pixel off the centre line.
  Scene strided = MakeScene();
  strided.depth.stride = 2;
  strided.depth.depth = cv::Mat(50, 50, CV_32F, cv::Scalar(kDepth));
  MoveThinPartDepthsToTheSurface(
      strided.view, TubeOffsetsPx(strided.view, 4.0, strided.depth),
      &strided.depth);
  EXPECT_NEAR((kDepth - strided.depth.depth.at<float>(21, 25)) / kFootprint,
              std::sqrt(3.5 * 3.5 - 1.0), 1e-3);
  EXPECT_EQ(strided.depth.depth.at<float>(35, 25), kDepth);  // row 70
}

}  // namespace
}  // namespace ento3d
