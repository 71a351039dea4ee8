#include "stacking/slice_alignment.h"

#include <cmath>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "stacking/synthetic_stack.h"

namespace ento3d {
namespace {

// Largest distance over the frame's corners between where two transforms
// send a reference pixel.
double MaxCornerError(const cv::Matx23d& a, const cv::Matx23d& b,
                      cv::Size size) {
  double worst = 0;
  for (double x : {0.0, size.width - 1.0}) {
    for (double y : {0.0, size.height - 1.0}) {
      const cv::Vec3d p(x, y, 1);
      worst = std::max(worst, cv::norm(a * p - b * p));
    }
  }
  return worst;
}

std::vector<cv::Mat> Grays(const std::vector<cv::Mat>& slices) {
  std::vector<cv::Mat> grays;
  for (const cv::Mat& s : slices) {
    cv::Mat g;
    cv::cvtColor(s, g, cv::COLOR_BGR2GRAY);
    grays.push_back(g);
  }
  return grays;
}

TEST(SliceAlignment, RecoversKnownSimilarityOfEverySlice) {
  SyntheticStackOptions o;
  o.width = 320;
  o.height = 240;
  o.magnification = 1.02;
  o.rotation_deg = 0.2;
  o.shift_px = {1.5, -1.0};
  const SyntheticStack stack = MakeSyntheticStack(o);
  AlignOptions options;
  options.finest_scale = 1.0;
  std::vector<double> correlations;
  const std::vector<SliceFromRef> estimated =
      AlignStackSlices(Grays(stack.slices), 0, 1.0, options, &correlations);
  ASSERT_EQ(estimated.size(), stack.slices.size());
  for (size_t k = 0; k < estimated.size(); ++k) {
    EXPECT_LT(MaxCornerError(estimated[k], stack.slice_from_ref[k],
                             stack.truth.size()),
              0.5)
        << "slice " << k;
    EXPECT_NEAR(TransformScale(estimated[k]), std::pow(1.02, k), 2e-3);
    EXPECT_GT(correlations[k], 0.8);
  }
}

TEST(SliceAlignment, ReferenceInTheMiddleAndHalfResolution) {
  SyntheticStackOptions o;
  o.width = 320;
  o.height = 240;
  const SyntheticStack stack = MakeSyntheticStack(o);
  std::vector<cv::Mat> small;
  for (const cv::Mat& g : Grays(stack.slices)) {
    cv::Mat s;
    cv::resize(g, s, cv::Size(), 0.5, 0.5, cv::INTER_AREA);
    small.push_back(s);
  }
  const int reference = 3;
  const std::vector<SliceFromRef> estimated =
      AlignStackSlices(small, reference, 0.5, AlignOptions());
  const cv::Matx23d ref_from_0 = InvertAffine(stack.slice_from_ref[reference]);
  for (size_t k = 0; k < estimated.size(); ++k) {
    const cv::Matx23d truth =
        ComposeAffine(stack.slice_from_ref[k], ref_from_0);
    EXPECT_LT(MaxCornerError(estimated[k], truth, stack.truth.size()), 0.8)
        << "slice " << k;
  }
}

TEST(SliceAlignment, MedianRejectsAnOutlierView) {
  const cv::Matx23d good(1.01, 0, 2, 0, 1.01, -1);
  const cv::Matx23d bad(1.3, 0.2, 40, -0.1, 0.8, 9);
  const auto median = MedianTransforms({{good}, {bad}, {good}});
  EXPECT_LT(cv::norm(median[0] - good, cv::NORM_INF), 1e-12);
}

TEST(SliceAlignment, ValidRegionOfAMagnifiedSliceIsTheWholeFrame) {
  const cv::Size size(100, 80);
  // A magnified slice sees only the centre of the reference frame.
  const cv::Matx23d magnified(1.2, 0, -10, 0, 1.2, -8);
  const cv::Mat inside = ValidRegion(magnified, size, 0.0);
  EXPECT_EQ(inside.at<uchar>(40, 50), 255);
  EXPECT_EQ(inside.at<uchar>(0, 0), 0);
  // Reference (50, 40) -> (50, 40): inside; (0, 0) -> (-10, -8): outside.
  const cv::Matx23d shrunk(0.8, 0, 10, 0, 0.8, 8);
  EXPECT_EQ(cv::countNonZero(ValidRegion(shrunk, size, 0.0)), size.area());
}

TEST(SliceAlignment, RailGeometryMagnifiesAboutThePrincipalPoint) {
  RailGeometry rail;
  rail.rail_mm = {0, 1, 2};
  rail.focus_distance_mm = 80;
  rail.principal_point_offset_px = {4, -2};
  ASSERT_TRUE(rail.Valid(3));
  EXPECT_FALSE(rail.Valid(4));
  const cv::Size size(101, 81);
  const std::vector<SliceFromRef> t = RailTransforms(rail, 1, size);
  ASSERT_EQ(t.size(), 3u);
  // Slice 2's sharp content is 81 mm from the reference camera, slice 0's
  // 79 mm: magnified by 81/80 and 79/80 relative to the reference.
  EXPECT_NEAR(TransformScale(t[2]), 81.0 / 80, 1e-12);
  EXPECT_NEAR(TransformScale(t[0]), 79.0 / 80, 1e-12);
  EXPECT_NEAR(TransformScale(t[1]), 1.0, 1e-12);
  // The principal point stays put.
  const cv::Point2d c(50 + 4, 40 - 2);
  for (const SliceFromRef& m : t) {
    EXPECT_NEAR(m(0, 0) * c.x + m(0, 1) * c.y + m(0, 2), c.x, 1e-9);
    EXPECT_NEAR(m(1, 0) * c.x + m(1, 1) * c.y + m(1, 2), c.y, 1e-9);
  }
}

}  // namespace
}  // namespace ento3d
