#include "synth/mask_metrics.h"

#include <cmath>

#include <gtest/gtest.h>

#include "core/error.h"

namespace ento3d {
namespace {

cv::Mat Rectangle(int x, int y, int width, int height,
                  cv::Size size = {60, 50}) {
  cv::Mat mask = cv::Mat::zeros(size, CV_8UC1);
  mask(cv::Rect(x, y, width, height)).setTo(255);
  return mask;
}

TEST(MaskMetrics, IouOfTwoKnownRectangles) {
  // 10x10 squares overlapping by half: TP 50, union 150.
  const MaskScores s =
      ScoreMask(CountMask(Rectangle(5, 0, 10, 10), Rectangle(0, 0, 10, 10), {},
                          MaskMetricsOptions{}));
  EXPECT_NEAR(s.iou, 1.0 / 3.0, 1e-12);
  EXPECT_NEAR(s.precision, 0.5, 1e-12);
  EXPECT_NEAR(s.recall, 0.5, 1e-12);
}

TEST(MaskMetrics, BoundaryFOfAShiftedSquare) {
  const cv::Mat truth = Rectangle(10, 10, 20, 20);
  // Shifted by 1 px: every boundary pixel is within 2 px of the other's.
  const MaskScores near = ScoreMask(
      CountMask(Rectangle(11, 10, 20, 20), truth, {}, MaskMetricsOptions{}));
  EXPECT_DOUBLE_EQ(near.boundary_f, 1.0);
  EXPECT_LT(near.iou, 1.0);
  // Shifted by 5 px: of the 76 boundary pixels, 17 + 17 on the top and
  // bottom rows and 4 on one side lie within 2 px: F = 38 / 76.
  const MaskCounts far =
      CountMask(Rectangle(15, 10, 20, 20), truth, {}, MaskMetricsOptions{});
  EXPECT_EQ(far.truth_boundary, 76);
  EXPECT_EQ(far.estimate_boundary_matched, 38);
  const MaskScores s = ScoreMask(far);
  EXPECT_NEAR(s.boundary_precision, 0.5, 1e-12);
  EXPECT_NEAR(s.boundary_recall, 0.5, 1e-12);
  EXPECT_NEAR(s.boundary_f, 0.5, 1e-12);
  MaskMetricsOptions strict;
  strict.boundary_tolerance_px = 0.0;
  EXPECT_LT(ScoreMask(CountMask(Rectangle(15, 10, 20, 20), truth, {}, strict))
                .boundary_f,
            0.5);
}

TEST(MaskMetrics, PartRecallFromTheLabelImage) {
  // Truth: a body (label 1) and a 1-px leg (label 2) of 20 pixels; the
  // estimate covers the body and half the leg.
  cv::Mat labels = cv::Mat::zeros(50, 60, CV_8UC1);
  labels(cv::Rect(10, 10, 20, 20)).setTo(1);
  labels(cv::Rect(30, 20, 20, 1)).setTo(2);
  const cv::Mat truth = (labels > 0);
  cv::Mat estimate = Rectangle(10, 10, 20, 20);
  estimate(cv::Rect(30, 20, 10, 1)).setTo(255);
  const MaskScores s =
      ScoreMask(CountMask(estimate, truth, labels, MaskMetricsOptions{}));
  EXPECT_DOUBLE_EQ(s.part_recall.at(1), 1.0);
  EXPECT_DOUBLE_EQ(s.part_recall.at(2), 0.5);
  EXPECT_DOUBLE_EQ(s.thin_recall, 0.5);
  EXPECT_DOUBLE_EQ(s.precision, 1.0);
  EXPECT_NEAR(s.recall, 410.0 / 420.0, 1e-12);
}

TEST(MaskMetrics, PoolingAddsCounts) {
  const MaskMetricsOptions options;
  MaskCounts total =
      CountMask(Rectangle(0, 0, 10, 10), Rectangle(0, 0, 10, 10), {}, options);
  total.Add(
      CountMask(Rectangle(0, 0, 10, 10), Rectangle(0, 0, 10, 30), {}, options));
  EXPECT_NEAR(ScoreMask(total).iou, 200.0 / 400.0, 1e-12);
}

TEST(MaskMetrics, EmptyMasksAndBadInputs) {
  const cv::Mat empty = cv::Mat::zeros(20, 20, CV_8UC1);
  const MaskScores s =
      ScoreMask(CountMask(empty, empty, {}, MaskMetricsOptions{}));
  EXPECT_DOUBLE_EQ(s.iou, 1.0);
  EXPECT_DOUBLE_EQ(s.boundary_f, 1.0);
  EXPECT_TRUE(std::isnan(s.precision));
  EXPECT_THROW(
      CountMask(empty, Rectangle(0, 0, 5, 5), {}, MaskMetricsOptions{}), Error);
  MaskMetricsOptions bad;
  bad.boundary_tolerance_px = -1;
  EXPECT_THROW(CountMask(empty, empty, {}, bad), OptionError);
}

}  // namespace
}  // namespace ento3d
