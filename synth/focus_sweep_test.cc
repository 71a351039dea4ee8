#include "synth/focus_sweep.h"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "core/error.h"
#include "synth/image_metrics.h"
#include "synth/render_defocus.h"
#include "synth/render_sensor.h"
#include "synth/render_view.h"
#include "synth/scene_rig.h"

namespace ento3d {
namespace {

// Points on a sphere of radius `r` about the rotation centre.
std::vector<Eigen::Vector3f> Sphere(float r) {
  std::vector<Eigen::Vector3f> points;
  for (int i = 0; i < 40; ++i) {
    for (int j = 0; j < 80; ++j) {
      const float theta = 3.14159265f * (i + 0.5f) / 40;
      const float phi = 6.2831853f * j / 80;
      points.emplace_back(r * std::sin(theta) * std::cos(phi),
                          r * std::sin(theta) * std::sin(phi),
                          r * std::cos(theta));
    }
  }
  return points;
}

TEST(FocusSweepTest, CoversTheDepthRangeWithinHalfAStep) {
  SynthRigOptions o;
  const RigModel rig(MakeSynthRig(o));
  const double d = rig.config().geometry.distance_mm;
  const FocusSweep sweep = PlanFocusSweep(rig, Sphere(5.0f), 0, 1.0);
  EXPECT_NEAR(sweep.near_depth_mm, d - 5, 0.02);
  EXPECT_NEAR(sweep.far_depth_mm, d + 5, 0.02);
  EXPECT_EQ(sweep.slices, 10);  // 10 mm of depth in 1 mm steps
  EXPECT_NEAR(sweep.PlaneDepthAtSliceZero(0), d - 4.5, 0.02);
  EXPECT_NEAR(sweep.PlaneDepthAtSliceZero(9), d + 4.5, 0.02);
  EXPECT_NEAR(sweep.WorstDefocusMm(), 0.5, 0.02);
  // A finer step needs more slices; a given count is centred.
  EXPECT_EQ(PlanFocusSweep(rig, Sphere(5.0f), 0, 0.5).slices, 20);
  const FocusSweep four = PlanFocusSweep(rig, Sphere(5.0f), 4, 1.0);
  EXPECT_EQ(four.slices, 4);
  EXPECT_NEAR(four.PlaneDepthAtSliceZero(0), d - 1.5, 0.02);
  EXPECT_NEAR(four.WorstDefocusMm(), 3.5, 0.02);
  EXPECT_THROW(PlanFocusSweep(rig, Sphere(5.0f), 0, 0.0), OptionError);
  EXPECT_THROW(PlanFocusSweep(rig, {}, 0, 1.0), OptionError);
  EXPECT_THROW(PlanFocusSweep(rig, Sphere(5.0f), 60, 1.0), OptionError);
}

TEST(FocusSweepTest, DepthOfFieldMatchesTheCircleOfConfusion) {
  DefocusOptions o;
  o.focus_distance_mm = 100;
  const double dof = DepthOfFieldMm(1850, o, 1.0);
  // The blur at either end of the range is the 1 px limit.
  const double k = 1.0 / (1850 * o.lens_focal_length_mm / o.f_number);
  const double near = 1.0 / (0.01 + k), far = 1.0 / (0.01 - k);
  EXPECT_NEAR(dof, far - near, 1e-9);
  EXPECT_NEAR(CircleOfConfusionPx(near, 1850, o), 1.0, 1e-9);
  EXPECT_NEAR(CircleOfConfusionPx(far, 1850, o), 1.0, 1e-9);
}

// The default sweep brings every surface point into focus in some slice:
// the best slice per pixel, chosen from the true depth, comes close to the
// all-in-focus image, while the middle slice alone, registered the same
// way, does not.
TEST(FocusSweepTest, OracleFusionOfTheDefaultSweepIsSharp) {
  SynthRigOptions o;
  o.tilt_count = 1;
  o.pan_count = 4;
  o.width = 320;
  o.height = 240;
  const RigModel rig(MakeSynthRig(o));
  const Specimen specimen = MakeSpecimen({});
  const SpecimenRenderer renderer(specimen, {});
  const FocusSweep sweep =
      PlanFocusSweep(rig, specimen.Mesh().vertices, 0, 1.0);
  ASSERT_GT(sweep.slices, 10);
  EXPECT_LE(sweep.WorstDefocusMm(), 0.5 + 1e-9);
  const Camera camera = rig.MakeCamera();
  DefocusOptions defocus;
  defocus.focus_distance_mm = sweep.focus_distance_mm;
  const RigView& view = rig.views()[1];  // side view: the longest depths
  // No vignetting: it is fixed to the sensor, so the magnified slices carry
  // it at other image points than the truth (the stacker's gain field
  // handles it); this test is about defocus alone.
  SensorOptions sensor;
  sensor.vignetting = 0;
  std::vector<cv::Mat> slices;
  std::vector<Rigid3> poses;
  RenderedView reference;
  for (int s = 0; s < sweep.slices; ++s) {
    poses.push_back(rig.CamFromWorld(view, s));
    RenderedView v = renderer.Render(camera, poses.back(), &poses[0]);
    const cv::Mat blurred = ApplyDefocus(v.color, v.DepthOfCoveredPixels(),
                                         camera.MeanFocalLength(), defocus,
                                         cv::Vec3f(0.78f, 0.80f, 0.84f));
    slices.push_back(FinishImage(blurred, sensor, 11 + s));
    if (s == 0) reference = std::move(v);
  }
  SensorOptions noise_free = sensor;
  noise_free.noise_sigma = 0;
  const cv::Mat truth = FinishImage(reference.color, noise_free, 0);
  const cv::Mat oracle =
      OracleFocusFusion(slices, poses, poses[0], reference.depth, camera,
                        sweep.focus_distance_mm);
  const int mid = sweep.slices / 2;
  const cv::Mat one =
      OracleFocusFusion({slices[mid]}, {poses[mid]}, poses[0], reference.depth,
                        camera, sweep.focus_distance_mm);
  const ImageScores best =
      CompareImages(oracle, truth, reference.mask, ImageMetricsOptions());
  const ImageScores middle =
      CompareImages(one, truth, reference.mask, ImageMetricsOptions());
  // Measured 33.3 dB here (f/8), and 25.5 dB for the middle slice alone:
  // what is left are halos of far defocused occluders (legs in front of
  // the body) and resampling under the up to 24 % magnification change of
  // the sweep, not points out of focus.
  EXPECT_GE(best.psnr_db, 32.0);

  EXPECT_LT(middle.psnr_db, best.psnr_db - 6);
}

}  // namespace
}  // namespace ento3d
