#include "stacking/focus_measure.h"

#include <string>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

namespace ento3d {
namespace {

// Two slices of a thin, faint far leg three pixels from the high-contrast
// outline of a nearer body: in `near_slice` the outline is sharp and the
// leg blurred, in `far_slice` the other way round.
struct LegBesideEdge {
  cv::Mat near_slice, far_slice;
  static constexpr int kEdgeColumn = 20;
  static constexpr int kLegColumn = 24;  // 2 pixels wide: 24 and 25
};

LegBesideEdge MakeLegBesideEdge() {
  cv::Mat edge(64, 64, CV_32F, cv::Scalar(200));
  edge.colRange(0, LegBesideEdge::kEdgeColumn).setTo(60);
  cv::Mat leg(64, 64, CV_32F, cv::Scalar(0));
  leg.colRange(LegBesideEdge::kLegColumn, LegBesideEdge::kLegColumn + 2)
      .setTo(-20);
  cv::Mat blurred_edge, blurred_leg;
  cv::GaussianBlur(edge, blurred_edge, cv::Size(), 2.0);
  cv::GaussianBlur(leg, blurred_leg, cv::Size(), 2.0);
  LegBesideEdge s;
  s.near_slice = edge + blurred_leg;
  s.far_slice = blurred_edge + leg;
  return s;
}

TEST(FocusMeasure, LocalWindowKeepsAFarLegBesideANearEdge) {
  const LegBesideEdge s = MakeLegBesideEdge();
  FocusMeasureOptions wide;
  wide.presmooth_sigma = 0.5;
  FocusMeasureOptions local = wide;
  local.local_sigma = 0.7;
  const cv::Point leg(LegBesideEdge::kLegColumn, 32);
  const cv::Point edge(LegBesideEdge::kEdgeColumn, 32);
  // The wide window alone: the near outline's energy outweighs the leg's
  // own, so the leg would be taken from the slice that blurs it.
  EXPECT_GT(FocusMeasure(s.near_slice, wide).at<float>(leg),
            FocusMeasure(s.far_slice, wide).at<float>(leg));
  // With the local window the leg is sharpest where it is in focus...
  EXPECT_LT(FocusMeasure(s.near_slice, local).at<float>(leg),
            FocusMeasure(s.far_slice, local).at<float>(leg));
  // ...and the outline still where the outline is.
  EXPECT_GT(FocusMeasure(s.near_slice, local).at<float>(edge),
            FocusMeasure(s.far_slice, local).at<float>(edge));
}

TEST(FocusMeasure, NoiseFloorFollowsTheMeasure) {
  // The floor is the measure's mean on noise, with or without the local
  // window: a noise image's measure averages to it.
  for (const double local_sigma : {0.0, 0.7}) {
    FocusMeasureOptions options;
    options.local_sigma = local_sigma;
    cv::Mat noise(256, 256, CV_32F);
    cv::RNG rng(7);
    rng.fill(noise, cv::RNG::NORMAL, 100.0, 2.0);
    const double mean = cv::mean(FocusMeasure(noise, options))[0];
    EXPECT_NEAR(mean / FocusNoiseFloor(2.0, options), 1.0, 0.1)
        << "local_sigma " << local_sigma;
  }
}

TEST(FocusMeasure, RejectsALocalWindowWiderThanTheWindow) {
  FocusMeasureOptions options;
  std::string error;
  EXPECT_TRUE(options.Check(&error));
  options.local_sigma = 3.0;  // window_sigma is 2
  EXPECT_FALSE(options.Check(&error));
  EXPECT_NE(error.find("local-sigma"), std::string::npos);
  options.local_sigma = 0.1;
  EXPECT_FALSE(options.Check(&error));
}

}  // namespace
}  // namespace ento3d
