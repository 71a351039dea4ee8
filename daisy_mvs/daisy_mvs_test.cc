#include "daisy_mvs/daisy_mvs.h"

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "core/image_io.h"
#include "core/ply_io.h"
#include "core/rig_model.h"
#include "core/test_util.h"
#include "daisy_mvs/colmap_depth_map.h"
#include "daisy_mvs/epipolar_matcher.h"
#include "daisy_mvs/image_preparation.h"
#include "daisy_mvs/photometric_refinement.h"

namespace ento3d {
namespace {

constexpr double kSphereRadius = 10.0;

// A smooth solid texture: a sum of 3D sinusoids, so views agree exactly.
double Texture(const Eigen::Vector3d& x) {
  static const double kWaves[][5] = {
      {1.3, 0.2, -0.7, 0.3, 40},  {-0.4, 2.1, 0.5, 1.1, 35},
      {0.9, -1.2, 1.8, 2.0, 30},  {2.7, 0.8, 0.1, 0.7, 20},
      {-1.9, -2.2, 1.0, 1.7, 18}, {0.3, 1.4, -2.9, 0.2, 22},
      {3.5, -1.1, 2.2, 1.3, 12},  {-2.8, 3.1, -0.6, 2.4, 12}};
  double value = 128;
  for (const auto& w : kWaves)
    value += w[4] * std::sin(w[0] * x.x() + w[1] * x.y() + w[2] * x.z() + w[3]);
  return value;
}

// Renders a textured sphere at the origin with 2x2 supersampling; returns
// the true depth too. With `head_lamp` the texture is shaded by a lamp 25 mm
// above the lens (30 % ambient), so each view shades a point differently.
MvsView RenderView(const Camera& camera, const Rigid3& cam_from_world,
                   const std::string& name, cv::Mat* true_depth,
                   bool head_lamp = false) {
  MvsView view;
  view.name = name;
  view.camera = camera;
  view.cam_from_world = cam_from_world;
  view.gray = cv::Mat(camera.height, camera.width, CV_8U);
  view.mask = cv::Mat::zeros(camera.height, camera.width, CV_8U);
  *true_depth = cv::Mat::zeros(camera.height, camera.width, CV_32F);
  const Rigid3 world_from_cam = cam_from_world.Inverse();
  const Eigen::Vector3d centre = world_from_cam.translation;
  const Eigen::Vector3d lamp = world_from_cam * Eigen::Vector3d(0, -25, 0);
  for (int y = 0; y < camera.height; ++y) {
    for (int x = 0; x < camera.width; ++x) {
      double sum = 0;
      int hits = 0;
      for (int s = 0; s < 4; ++s) {
        const Eigen::Vector2d px(x + 0.25 + 0.5 * (s % 2),
                                 y + 0.25 + 0.5 * (s / 2));
        const Eigen::Vector3d ray =
            world_from_cam.rotation * camera.RayFromPixel(px);
        BoundingSphere sphere;
        sphere.radius = kSphereRadius;
        double near_depth, far_depth;
        if (RayDepthRange(centre, ray, sphere, &near_depth, &far_depth)) {
          const Eigen::Vector3d p = centre + near_depth * ray;
          double shade = 1.0;
          if (head_lamp) {
            shade = 0.3 + 0.7 * std::max(0.0, p.normalized().dot(
                                                  (lamp - p).normalized()));
          }
          // Under the lamp a faint texture (a quarter of the contrast), as
          // on a specimen, so that the shading weighs in the windows.
          sum += head_lamp ? shade * (128 + 0.25 * (Texture(p) - 128))
                           : Texture(p);
          ++hits;
        } else {
          sum += 20;
        }
      }
      view.gray.at<uint8_t>(y, x) = cv::saturate_cast<uint8_t>(sum / 4);
      if (hits == 4) view.mask.at<uint8_t>(y, x) = 255;
      const Eigen::Vector3d ray =
          world_from_cam.rotation *
          camera.RayFromPixel(Eigen::Vector2d(x + 0.5, y + 0.5));
      BoundingSphere sphere;
      sphere.radius = kSphereRadius;
      double near_depth, far_depth;
      if (RayDepthRange(centre, ray, sphere, &near_depth, &far_depth)) {
        true_depth->at<float>(y, x) = static_cast<float>(near_depth);
      }
    }
  }
  return view;
}

struct SphereScene {
  std::vector<MvsView> views;
  std::vector<cv::Mat> true_depths;
};

// Views on two tilts (-15, 15) x `pans`; `render` false leaves the images
// empty (poses only).
SphereScene MakeScene(int pans, bool render = true, bool head_lamp = false) {
  RigConfig config;
  config.camera.model = "PINHOLE";
  config.camera.width = 240;
  config.camera.height = 180;
  config.camera.pixel_size_mm =
      65.0 / 1000.0;  // f = 1000 px at 150 mm: 1 mm = 6.7 px
  config.acquisition.tilts_deg = {-15, 15};
  config.acquisition.pan_count = pans;
  config.acquisition.pan_step_deg = 360.0 / pans;
  const RigModel rig(config);
  SphereScene scene;
  for (const RigView& v : rig.views()) {
    cv::Mat depth;
    if (render) {
      scene.views.push_back(RenderView(rig.MakeCamera(), rig.CamFromWorld(v),
                                       v.name, &depth, head_lamp));
    } else {
      MvsView view;
      view.name = v.name;
      view.camera = rig.MakeCamera();
      view.cam_from_world = rig.CamFromWorld(v);
      scene.views.push_back(view);
    }
    scene.views.back().image_id = v.index + 1;
    scene.true_depths.push_back(depth);
  }
  return scene;
}

TEST(DaisyMvs, NeighboursCoverPanAndTilt) {
  const SphereScene scene = MakeScene(20, false);
  BoundingSphere sphere;
  sphere.radius = 12;
  const std::vector<int> n = SelectNeighbours(scene.views, 1, sphere, 4, 5, 50);
  ASSERT_EQ(n.size(), 4u);
  // View 1 is tilt 0 (-15 deg), pan 1: pans 0 and 2 and the view above.
  EXPECT_NE(std::find(n.begin(), n.end(), 0), n.end());
  EXPECT_NE(std::find(n.begin(), n.end(), 2), n.end());
  EXPECT_NE(std::find(n.begin(), n.end(), 21), n.end());
}

// The hull bound on the search: a point between view A and the sphere is
// inside A's mask but, 13 mm off the centre, outside the silhouette of B at
// 90 degrees; an inner point is inside both; off B's image says nothing.
TEST(DaisyMvs, SearchCarvingKeepsTheInsideAndCutsTheRest) {
  const SphereScene scene = MakeScene(8);
  const MvsView& a = scene.views[0];
  const MvsView& b = scene.views[2];  // pan 90 degrees, the same tilt
  const Eigen::Vector3d towards_a = a.Centre().normalized();
  SearchCarving both;
  both.Add(a, a.mask);
  both.Add(b, b.mask);
  both.allowed_misses = 0;
  EXPECT_TRUE(both.Inside(9.0 * towards_a));
  EXPECT_FALSE(both.Inside(13.0 * towards_a));
  both.allowed_misses = 1;
  EXPECT_TRUE(both.Inside(13.0 * towards_a));
  SearchCarving only_b;
  only_b.Add(b, b.mask);
  only_b.allowed_misses = 0;
  EXPECT_FALSE(only_b.Inside(13.0 * towards_a));
  const Eigen::Vector3d b_right =
      b.cam_from_world.rotation.conjugate() * Eigen::Vector3d::UnitX();
  EXPECT_TRUE(only_b.Inside(13.0 * towards_a + 500.0 * b_right));
}

// The pooled hull mask keeps a single pixel (as its coarse pixel) and
// carving on it agrees with the full mask's inside.
TEST(DaisyMvs, HullMaskPoolsWithoutLosingThinParts) {
  cv::Mat mask = cv::Mat::zeros(900, 1400, CV_8U);
  mask.at<uint8_t>(451, 1001) = 255;
  const cv::Mat pooled = HullMask(mask);
  EXPECT_EQ(pooled.cols, 700);
  EXPECT_EQ(pooled.rows, 450);
  EXPECT_EQ(cv::countNonZero(pooled), 1);
  EXPECT_NE(pooled.at<uint8_t>(225, 500), 0);
  const cv::Mat small = cv::Mat::ones(480, 640, CV_8U);
  EXPECT_EQ(HullMask(small).data, small.data);  // narrow enough: as it is

  const SphereScene scene = MakeScene(8);
  const MvsView& a = scene.views[0];
  const MvsView& b = scene.views[2];
  cv::Mat coarse;
  cv::resize(b.mask, coarse, cv::Size(b.mask.cols / 2, b.mask.rows / 2), 0, 0,
             cv::INTER_AREA);
  coarse = coarse > 0;
  SearchCarving carving;
  carving.Add(b, coarse);
  carving.allowed_misses = 0;
  const Eigen::Vector3d towards_a = a.Centre().normalized();
  EXPECT_TRUE(carving.Inside(9.0 * towards_a));
  EXPECT_FALSE(carving.Inside(13.0 * towards_a));
  SearchCarving::Ray ray;
  carving.Prepare(a.Centre(), -a.Centre() / a.Centre().norm(), &ray);
  const double distance = a.Centre().norm();
  EXPECT_TRUE(carving.Inside(ray, distance - 9.0));
  EXPECT_FALSE(carving.Inside(ray, distance - 13.0));
}

// Carving the search keeps the sphere's depths (every true depth is inside
// every mask) and compares fewer samples.
TEST(DaisyMvs, SearchCarvingKeepsTheDepthsAndSkipsSamples) {
  const SphereScene scene = MakeScene(20);
  DaisyMvsOptions options;
  options.stride = 6;
  options.bounding_sphere_radius = 14;
  options.search_carving_views = 3;
  const DaisyMvsResult result = RunDaisyMvs(scene.views, options);
  EXPECT_GT(result.summary.carved_samples,
            result.summary.descriptor_comparisons / 4)
      << result.summary.Report();
  std::vector<double> errors;
  for (size_t v = 0; v < scene.views.size(); ++v) {
    const cv::Mat& depth = result.depths[v].depth;
    for (int r = 0; r < depth.rows; ++r)
      for (int c = 0; c < depth.cols; ++c) {
        const float d = depth.at<float>(r, c);
        const float truth = scene.true_depths[v].at<float>(r * 6, c * 6);
        if (d > 0) errors.push_back(std::abs(d - truth) / (truth / 1000.0));
      }
  }
  ASSERT_GT(errors.size(), 500u) << result.summary.Report();
  std::sort(errors.begin(), errors.end());
  EXPECT_LT(errors[errors.size() / 2], 1.0) << result.summary.Report();
}

TEST(DaisyMvs, RecoversSphereDepth) {
  const SphereScene scene = MakeScene(20);
  DaisyMvsOptions options;
  options.stride = 3;
  options.bounding_sphere_radius = 14;
  const DaisyMvsResult result = RunDaisyMvs(scene.views, options);
  EXPECT_EQ(result.summary.views_with_depth, 40) << result.summary.Report();

  // Per-pixel depth error against the truth, in ground pixels.
  std::vector<double> errors;
  long masked = 0;
  for (size_t i = 0; i < scene.views.size(); ++i) {
    const ViewDepth& vd = result.depths[i];
    for (int r = 0; r < vd.depth.rows; ++r) {
      for (int c = 0; c < vd.depth.cols; ++c) {
        const float truth = scene.true_depths[i].at<float>(r * 3, c * 3);
        if (scene.views[i].mask.at<uint8_t>(r * 3, c * 3) == 0) continue;
        ++masked;
        const float d = vd.depth.at<float>(r, c);
        if (d > 0) errors.push_back(std::abs(d - truth) / (truth / 1000.0));
      }
    }
  }
  ASSERT_FALSE(errors.empty());
  std::sort(errors.begin(), errors.end());
  const double median = errors[errors.size() / 2];
  const double p90 = errors[errors.size() * 9 / 10];
  const double coverage = static_cast<double>(errors.size()) / masked;
  std::printf("depth error (ground px): median %.3f, p90 %.3f; coverage %.3f\n",
              median, p90, coverage);
  EXPECT_LT(median, 1.0) << result.summary.Report();
  EXPECT_LT(p90, 4.0);
  EXPECT_GT(coverage, 0.6) << result.summary.Report();

  // Fused points lie on the sphere.
  ASSERT_GT(result.fused.size(), 1000u);
  std::vector<double> radial;
  for (const auto& p : result.fused.points)
    radial.push_back(std::abs(p.cast<double>().norm() - kSphereRadius));
  std::sort(radial.begin(), radial.end());
  EXPECT_LT(radial[radial.size() / 2], 0.15);  // ~1 ground pixel = 0.15 mm
  EXPECT_TRUE(result.fused.IsConsistent());
}

// The true depths of `ref` on its mask at every kRefineStride-th pixel,
// moved offset_px ground pixels along their rays (+ = behind).
constexpr int kRefineStride = 2;
ViewDepth OffsetTrueDepths(const MvsView& ref, const cv::Mat& truth,
                           double offset_px) {
  const double focal = ref.camera.MeanFocalLength();
  ViewDepth vd;
  vd.stride = kRefineStride;
  vd.depth = cv::Mat::zeros(ref.gray.rows / kRefineStride,
                            ref.gray.cols / kRefineStride, CV_32F);
  for (int r = 0; r < vd.depth.rows; ++r)
    for (int c = 0; c < vd.depth.cols; ++c)
      if (ref.mask.at<uint8_t>(r * kRefineStride, c * kRefineStride))
        vd.depth.at<float>(r, c) =
            truth.at<float>(r * kRefineStride, c * kRefineStride) *
            static_cast<float>(1 + offset_px / focal);
  return vd;
}

// Those depths refined against `neighbours`; the median |error| and signed
// error (+ = behind), in ground pixels, of the depths that moved.
struct RefinedErrors {
  PhotometricRefinementStats stats;
  size_t moved = 0;
  double median_abs = 0, median_signed = 0;
};
RefinedErrors RefineFromOffset(const MvsView& ref,
                               const std::vector<const MvsView*>& neighbours,
                               const cv::Mat& truth,
                               const DaisyMvsOptions& options,
                               double offset_px) {
  const double focal = ref.camera.MeanFocalLength();
  ViewDepth vd = OffsetTrueDepths(ref, truth, offset_px);
  const cv::Mat before = vd.depth.clone();
  RefinedErrors out;
  out.stats =
      RefineDepthsPhotometrically(ref, neighbours, options, cv::Mat(), &vd);
  std::vector<double> signed_error, error;
  for (int r = 0; r < vd.depth.rows; ++r) {
    for (int c = 0; c < vd.depth.cols; ++c) {
      const float d = vd.depth.at<float>(r, c);
      if (d <= 0 || d == before.at<float>(r, c)) continue;
      const double t = truth.at<float>(r * kRefineStride, c * kRefineStride);
      signed_error.push_back((d - t) / (t / focal));
      error.push_back(std::abs(signed_error.back()));
    }
  }
  out.moved = error.size();
  if (error.empty()) return out;
  std::sort(error.begin(), error.end());
  std::sort(signed_error.begin(), signed_error.end());
  out.median_abs = error[error.size() / 2];
  out.median_signed = signed_error[signed_error.size() / 2];
  return out;
}

// Depths moved 2 ground pixels behind (or 1.5 in front of) the sphere come
// back to it, without bias; with the window radius 0 nothing moves.
TEST(DaisyMvs, PhotometricRefinementReturnsDepthsToTheSurface) {
  const SphereScene scene = MakeScene(20);
  BoundingSphere sphere;
  sphere.radius = 12;
  const int reference = 1;
  std::vector<const MvsView*> neighbours;
  for (int j : SelectNeighbours(scene.views, reference, sphere, 4, 5, 50))
    neighbours.push_back(&scene.views[j]);
  const MvsView& ref = scene.views[reference];
  for (double offset_px : {2.0, -1.5}) {
    ViewDepth vd =
        OffsetTrueDepths(ref, scene.true_depths[reference], offset_px);
    const cv::Mat before = vd.depth.clone();
    DaisyMvsOptions off;
    off.ncc_window_radius = 0;
    EXPECT_EQ(RefineDepthsPhotometrically(ref, neighbours, off, cv::Mat(), &vd)
                  .refined,
              0);
    EXPECT_EQ(cv::norm(vd.depth, before, cv::NORM_INF), 0.0);
    // Depths marked to skip (here the left half) stay as matched.
    cv::Mat skip = cv::Mat::zeros(vd.depth.size(), CV_8U);
    skip.colRange(0, skip.cols / 2).setTo(255);
    ViewDepth half = vd;
    half.depth = vd.depth.clone();
    const PhotometricRefinementStats half_stats = RefineDepthsPhotometrically(
        ref, neighbours, DaisyMvsOptions(), skip, &half);
    EXPECT_GT(half_stats.skipped, 0);
    EXPECT_GT(half_stats.refined, 0);
    EXPECT_EQ(cv::norm(half.depth, before, cv::NORM_INF, skip), 0.0);

    const RefinedErrors e =
        RefineFromOffset(ref, neighbours, scene.true_depths[reference],
                         DaisyMvsOptions(), offset_px);
    EXPECT_EQ(e.stats.skipped, 0);
    // Most move; near the silhouette the minimum may lie at the bound.
    EXPECT_GT(e.stats.refined, 0.6 * e.stats.depths);
    ASSERT_GT(e.moved, 500u);
    SCOPED_TRACE(offset_px);
    std::printf(
        "offset %+.1f px: %ld of %ld refined (%ld at the search bound), "
        "median |error| %.3f px, signed %+.3f\n",
        offset_px, e.stats.refined, e.stats.depths, e.stats.at_bound,
        e.median_abs, e.median_signed);
    // Measured with the defaults: median |error| 0.44 px, signed +0.02 from
    // +2 px; 0.45 and -0.003 from -1.5 px (unbiased; the spread is that of
    // a 5 x 5 window on this smooth texture, whose minimum is broad).
    EXPECT_LT(e.median_abs, 0.6);
    EXPECT_LT(std::abs(e.median_signed), 0.15);
  }
}

// A lamp on the camera shades each point differently in each view: on a
// faint texture the shading's gradients weigh in NCC's windows and scatter
// the minima, unless the images are divided by their local mean first (as
// RunDaisyMvs does with ncc_shading_removal_sigma). Measured: median |error|
// 0.98 px shaded, 0.58 px with the shading removed (signed -0.02, +0.07).
TEST(DaisyMvs, ShadingRemovalSteadiesRefinementUnderAHeadLamp) {
  SphereScene scene = MakeScene(20, true, /*head_lamp=*/true);
  BoundingSphere sphere;
  sphere.radius = 12;
  const int reference = 1;
  const std::vector<int> chosen =
      SelectNeighbours(scene.views, reference, sphere, 4, 5, 50);
  const DaisyMvsOptions options;
  ASSERT_GT(options.ncc_shading_removal_sigma, 0);
  std::vector<MvsView> shading_free = scene.views;
  for (MvsView& v : shading_free)
    v.gray = RemoveShading(FillBackground(v.gray, v.mask),
                           options.ncc_shading_removal_sigma);
  std::vector<double> abs_error, bias;
  for (const std::vector<MvsView>* views : {&scene.views, &shading_free}) {
    std::vector<const MvsView*> neighbours;
    for (int j : chosen) neighbours.push_back(&(*views)[j]);
    const RefinedErrors e =
        RefineFromOffset((*views)[reference], neighbours,
                         scene.true_depths[reference], options, 1.5);
    ASSERT_GT(e.moved, 500u);
    std::printf("%s: median |error| %.3f px, signed %+.3f\n",
                views == &scene.views ? "shaded" : "shading removed",
                e.median_abs, e.median_signed);
    abs_error.push_back(e.median_abs);
    bias.push_back(e.median_signed);
  }
  EXPECT_LT(abs_error[1], 0.75 * abs_error[0]);
  EXPECT_LT(abs_error[1], 0.7);
  EXPECT_LT(std::abs(bias[1]), 0.15);
}

TEST(DaisyMvsOptions, CameraLampShadingScalesWithTheWidth) {
  DaisyMvsOptions options;
  EXPECT_EQ(options.ShadingSigmaForWidth(1600), 0.0);  // fixed lights: off
  options.camera_lamp = true;
  EXPECT_NEAR(options.ShadingSigmaForWidth(1600), 4.0, 0.01);
  EXPECT_NEAR(options.ShadingSigmaForWidth(640), 1.6, 0.01);
  EXPECT_DOUBLE_EQ(options.ShadingSigmaForWidth(2736),
                   DaisyMvsOptions::kCameraLampShadingSigma);
  options.shading_removal_sigma = 2.5;  // given: used as it is
  EXPECT_EQ(options.ShadingSigmaForWidth(640), 2.5);
}

TEST(DaisyMvs, BadViewsAreSkippedWithWarnings) {
  SphereScene scene = MakeScene(20);
  scene.views[3].mask.setTo(0);
  DaisyMvsOptions options;
  options.stride = 8;
  options.bounding_sphere_radius = 14;
  const DaisyMvsResult result = RunDaisyMvs(scene.views, options);
  ASSERT_FALSE(result.summary.warnings.empty());
  EXPECT_NE(result.summary.warnings[0].find("t0_p03"), std::string::npos);
  EXPECT_TRUE(result.depths[3].depth.empty());
  EXPECT_GT(result.summary.views_with_depth, 35);

  // A view far from all others has no neighbours and is skipped, not fatal.
  std::vector<MvsView> lonely = {scene.views[0]};
  const DaisyMvsResult alone = RunDaisyMvs(lonely, options);
  EXPECT_EQ(alone.summary.views_with_depth, 0);
  EXPECT_FALSE(alone.summary.warnings.empty());

  // A depth range that misses the scene: every view warns, none crashes.
  DaisyMvsOptions away = options;
  away.bounding_sphere_radius = 1;
  away.bounding_sphere_centre[0] = 500;
  const DaisyMvsResult missed = RunDaisyMvs(scene.views, away);
  EXPECT_EQ(missed.summary.views_with_depth, 0);
  ASSERT_EQ(missed.summary.warnings.size(), scene.views.size());
  for (const std::string& w : missed.summary.warnings)
    EXPECT_EQ(w.rfind("view t", 0), 0u) << w;

  DaisyMvsOptions bad = options;
  bad.min_consistent_pairs = 9;
  EXPECT_THROW(RunDaisyMvs(scene.views, bad), OptionError);
}

TEST(DaisyMvs, WritesOutputs) {
  const SphereScene scene = MakeScene(20);
  DaisyMvsOptions options;
  options.stride = 8;
  options.bounding_sphere_radius = 14;
  const DaisyMvsResult result = RunDaisyMvs(scene.views, options);
  const auto dir = testing::FreshTempDir("daisy_mvs_outputs");
  WriteDaisyMvsResult(result, scene.views, dir);
  EXPECT_TRUE(std::filesystem::exists(dir / "depth" / "t0_p00.pfm"));
  EXPECT_TRUE(std::filesystem::exists(dir / "depth_preview" / "t1_p05.png"));
  EXPECT_EQ(ReadPlyPointCloud(dir / "fused.ply").size(), result.fused.size());

  // The COLMAP-format maps hold the same values.
  const cv::Mat depth =
      ReadColmapMap(dir / "stereo" / "depth_maps" / "t0_p00.png.geometric.bin");
  ASSERT_EQ(depth.size(), result.depths[0].depth.size());
  EXPECT_EQ(cv::norm(depth, result.depths[0].depth, cv::NORM_INF), 0.0);
  const cv::Mat normal = ReadColmapMap(dir / "stereo" / "normal_maps" /
                                       "t0_p00.png.geometric.bin");
  ASSERT_EQ(normal.type(), CV_32FC3);
  EXPECT_EQ(cv::norm(normal, result.depths[0].normal, cv::NORM_INF), 0.0);
  EXPECT_TRUE(std::filesystem::exists(dir / "stereo" / "fusion.cfg"));
}

TEST(DaisyMvs, SplitRunsFuseFromStoredMapsLikeOneRun) {
  const SphereScene scene = MakeScene(12);
  DaisyMvsOptions options;
  options.stride = 8;
  options.bounding_sphere_radius = 14;
  const int n = static_cast<int>(scene.views.size());
  const DaisyMvsResult whole = RunDaisyMvs(scene.views, options);

  // Two processes each match half of the reference views into a store...
  const ViewDepthStore store(testing::FreshTempDir("daisy_mvs_store"));
  DaisyMvsRun part;
  part.store = &store;
  part.end_view = n / 2;
  const DaisyMvsResult first = RunDaisyMvs(scene.views, options, {}, part);
  EXPECT_TRUE(first.summary.partial);
  EXPECT_EQ(first.summary.matched_views, n / 2);
  EXPECT_TRUE(first.fused.empty());
  part.first_view = n / 2;
  part.end_view = -1;
  EXPECT_EQ(RunDaisyMvs(scene.views, options, {}, part).summary.matched_views,
            n - n / 2);
  // ... and a last run over all views matches none and fuses the same cloud.
  DaisyMvsRun last;
  last.store = &store;
  const DaisyMvsResult fused = RunDaisyMvs(scene.views, options, {}, last);
  EXPECT_EQ(fused.summary.matched_views, 0) << fused.summary.Report();
  EXPECT_EQ(fused.summary.reused_views, n);
  ASSERT_EQ(fused.fused.size(), whole.fused.size());
  EXPECT_EQ(fused.fused.points, whole.fused.points);

  // Another matching option makes every stored map stale; `fresh` ignores
  // them; a changed image makes its own map and its neighbours' stale.
  DaisyMvsOptions other = options;
  other.ratio_threshold = 1.3;
  EXPECT_EQ(RunDaisyMvs(scene.views, other, {}, last).summary.reused_views, 0);
  last.fresh = true;
  EXPECT_EQ(RunDaisyMvs(scene.views, other, {}, last).summary.matched_views, n);
  last.fresh = false;
  std::vector<MvsView> edited = scene.views;
  edited[0].gray = edited[0].gray.clone();
  edited[0].gray.at<uchar>(90, 120) ^= 0xff;
  const DaisyMvsSummary after_edit =
      RunDaisyMvs(edited, other, {}, last).summary;
  EXPECT_GT(after_edit.matched_views, 1);
  EXPECT_LT(after_edit.matched_views, n);

  // A part without a store, or out of range, is refused.
  DaisyMvsRun no_store;
  no_store.end_view = 2;
  EXPECT_THROW(RunDaisyMvs(scene.views, options, {}, no_store), OptionError);
  part.first_view = n + 1;
  EXPECT_THROW(RunDaisyMvs(scene.views, options, {}, part), OptionError);
}

TEST(DaisyMvs, ColmapMapLayoutIsChannelPlanesRowByRow) {
  cv::Mat map(2, 3, CV_32FC3);
  for (int r = 0; r < 2; ++r)
    for (int c = 0; c < 3; ++c)
      map.at<cv::Vec3f>(r, c) = cv::Vec3f(r * 3 + c, 10 + r * 3 + c, 20);
  const auto dir = testing::FreshTempDir("daisy_mvs_colmap_map");
  WriteColmapMap(dir / "m.bin", map);
  std::ifstream in(dir / "m.bin", std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), {});
  ASSERT_EQ(bytes.substr(0, 6), "3&2&3&");
  ASSERT_EQ(bytes.size(), 6 + 18 * sizeof(float));
  float values[18];
  std::memcpy(values, bytes.data() + 6, sizeof(values));
  EXPECT_EQ(values[1], 1.0f);   // plane 0, row 0, column 1
  EXPECT_EQ(values[3], 3.0f);   // plane 0, row 1, column 0
  EXPECT_EQ(values[7], 11.0f);  // plane 1, row 0, column 1
  EXPECT_EQ(values[17], 20.0f);
  const cv::Mat back = ReadColmapMap(dir / "m.bin");
  EXPECT_EQ(cv::norm(back, map, cv::NORM_INF), 0.0);

  std::ofstream(dir / "bad.bin") << "3&2&";
  EXPECT_THROW(ReadColmapMap(dir / "bad.bin"), FormatError);
}

// `colmap stereo_fusion` reads our maps as a workspace (sparse model and
// images written here by hand) and fuses points on the sphere.
TEST(DaisyMvs, ColmapStereoFusionReadsTheMaps) {
  if (std::system("colmap help > /dev/null 2>&1") != 0)
    GTEST_SKIP() << "colmap is not installed";
  const SphereScene scene = MakeScene(20);
  DaisyMvsOptions options;
  options.stride = 4;
  options.bounding_sphere_radius = 14;
  const DaisyMvsResult result = RunDaisyMvs(scene.views, options);
  const auto dir = testing::FreshTempDir("daisy_mvs_colmap_fusion");
  WriteDaisyMvsResult(result, scene.views, dir);
  std::filesystem::create_directories(dir / "sparse");
  std::ofstream cameras(dir / "sparse" / "cameras.txt");
  std::ofstream images(dir / "sparse" / "images.txt");
  std::ofstream(dir / "sparse" / "points3D.txt");
  const Camera& camera = scene.views[0].camera;
  cameras << "1 PINHOLE " << camera.width << " " << camera.height << " "
          << camera.params[0] << " " << camera.params[1] << " "
          << camera.params[2] << " " << camera.params[3] << "\n";
  for (size_t i = 0; i < scene.views.size(); ++i) {
    const MvsView& v = scene.views[i];
    const Eigen::Quaterniond& q = v.cam_from_world.rotation;
    const Eigen::Vector3d& t = v.cam_from_world.translation;
    images << i + 1 << " " << q.w() << " " << q.x() << " " << q.y() << " "
           << q.z() << " " << t.x() << " " << t.y() << " " << t.z() << " 1 "
           << v.ImageName() << "\n\n";
    WriteImage(dir / "images" / v.ImageName(), v.gray);
  }
  cameras.close();
  images.close();
  const std::string command =
      "colmap stereo_fusion --workspace_path " + dir.string() +
      // No sparse points: COLMAP finds no overlapping views, so each pixel
      // is fused on its own.
      " --input_type geometric --StereoFusion.min_num_pixels 1 --output_path " +
      (dir / "colmap_fused.ply").string() + " > " +
      (dir / "colmap.log").string() + " 2>&1";
  ASSERT_EQ(std::system(command.c_str()), 0)
      << "see " << (dir / "colmap.log").string();
  const PointCloud fused = ReadPlyPointCloud(dir / "colmap_fused.ply");
  ASSERT_GT(fused.size(), 100u);
  std::vector<double> radial;
  for (const auto& p : fused.points)
    radial.push_back(std::abs(p.cast<double>().norm() - kSphereRadius));
  std::sort(radial.begin(), radial.end());
  EXPECT_LT(radial[radial.size() / 2], 0.3);
}

}  // namespace
}  // namespace ento3d
