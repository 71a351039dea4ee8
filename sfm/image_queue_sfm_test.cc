#include "sfm/image_queue_sfm.h"

#include <algorithm>
#include <random>
#include <utility>

#include <gtest/gtest.h>

#include "core/error.h"
#include "sfm/solver_setup.h"

namespace ento3d {
namespace {

constexpr int kWidth = 640, kHeight = 480;

Camera TestCamera(double focal = 600) {
  return Camera::FromFocalLength(CameraModelId::kSimplePinhole, focal, kWidth,
                                 kHeight);
}

// Cameras on an arc around the origin, looking at it.
std::vector<Rigid3> ArcPoses(int count, double step_deg, double first_deg) {
  std::vector<Rigid3> poses;
  for (int i = 0; i < count; ++i) {
    const double angle = (first_deg + i * step_deg) * M_PI / 180.0;
    const Eigen::Vector3d centre(4 * std::sin(angle), 0.3 * std::sin(3 * angle),
                                 -4 * std::cos(angle));
    const Eigen::Vector3d z = (-centre).normalized();
    const Eigen::Vector3d x = Eigen::Vector3d::UnitY().cross(z).normalized();
    const Eigen::Vector3d y = z.cross(x);
    Eigen::Matrix3d r;
    r << x.transpose(), y.transpose(), z.transpose();
    const Eigen::Quaterniond q(r);
    poses.emplace_back(q, -(q * centre));
  }
  return poses;
}

struct SyntheticScene {
  std::vector<SfmView> views;
  std::vector<SfmPairMatches> pairs;
  std::vector<Rigid3> poses;
};

// Random points in a cube, projected with pixel noise into each view (in a
// shuffled order); pairs within `window` are matched by the true
// correspondences, except across `break_after` (no overlap there). With
// `scaled_noise` each keypoint has a detection scale of 1, 2, 4 or 8 and
// noise of that many times `noise_px`, as a detector's would. A share
// `misplaced_share` of keypoints sits `misplaced_px` off in a random
// direction: a match to a neighbouring point that verification let pass.
SyntheticScene MakeScene(const std::vector<Rigid3>& poses, int window,
                         int break_after, unsigned seed, double focal = 600,
                         double half_size = 1, double noise_px = 0.3,
                         bool scaled_noise = false, double misplaced_share = 0,
                         double misplaced_px = 0) {
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> cube(-half_size, half_size);
  std::normal_distribution<double> noise(0, noise_px);
  std::uniform_real_distribution<double> unit(0, 1);
  const Camera camera = TestCamera(focal);
  std::vector<Eigen::Vector3d> points(1500);
  for (auto& p : points)
    p = Eigen::Vector3d(cube(random), cube(random), cube(random));
  SyntheticScene scene;
  scene.poses = poses;
  const int n = static_cast<int>(poses.size());
  // index[v][point] = keypoint index or -1.
  std::vector<std::vector<int>> index(n, std::vector<int>(points.size(), -1));
  for (int v = 0; v < n; ++v) {
    SfmView view;
    view.name = "view" + std::to_string(100 + v) + ".png";
    std::vector<int> order(points.size());
    for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
    std::shuffle(order.begin(), order.end(), random);
    for (const int p : order) {
      Eigen::Vector2d xy;
      if (!camera.Project(poses[v] * points[p], &xy)) continue;
      const double scale = scaled_noise ? double(1 << (random() % 4)) : 1.0;
      xy += scale * Eigen::Vector2d(noise(random), noise(random));
      if (misplaced_share > 0 && unit(random) < misplaced_share) {
        const double angle = 2 * M_PI * unit(random);
        xy += misplaced_px * Eigen::Vector2d(std::cos(angle), std::sin(angle));
      }
      if (xy.x() < 0 || xy.y() < 0 || xy.x() > kWidth || xy.y() > kHeight)
        continue;
      index[v][p] = static_cast<int>(view.keypoints.size());
      view.keypoints.push_back(xy);
      if (scaled_noise) view.scales.push_back(scale);
    }
    scene.views.push_back(view);
  }
  for (int a = 0; a < n; ++a)
    for (int b = a + 1; b <= std::min(n - 1, a + window); ++b) {
      if (a <= break_after && b > break_after) continue;
      SfmPairMatches pair{a, b, {}};
      for (size_t p = 0; p < points.size(); ++p)
        if (index[a][p] >= 0 && index[b][p] >= 0)
          pair.matches.emplace_back(index[a][p], index[b][p]);
      scene.pairs.push_back(pair);
    }
  return scene;
}

// Largest rotation error (degrees) after aligning the centres by a Sim3.
double MaxRotationErrorDeg(const Reconstruction& reconstruction,
                           const SyntheticScene& scene) {
  Eigen::Matrix3Xd source(3, reconstruction.images().size());
  Eigen::Matrix3Xd target(3, reconstruction.images().size());
  int column = 0;
  for (const auto& [id, image] : reconstruction.images()) {
    source.col(column) = image.ProjectionCentre();
    target.col(column) = scene.poses[id - 1].Centre();
    ++column;
  }
  const Sim3 truth_from_estimate = Sim3::Estimate(source, target);
  double worst = 0;
  for (const auto& [id, image] : reconstruction.images()) {
    const Rigid3 aligned =
        truth_from_estimate.TransformPose(image.cam_from_world);
    worst = std::max(worst, RotationDistanceDeg(aligned.rotation,
                                                scene.poses[id - 1].rotation));
  }
  return worst;
}

TEST(ImageQueueSfmTest, RegistersAWholeSequenceAccurately) {
  const SyntheticScene scene = MakeScene(ArcPoses(14, 6, -40), 3, 100, 1);
  ImageQueueSfmOptions options;
  options.queue_size = 6;
  options.queue_step = 3;
  const ImageQueueSfmSummary summary =
      RunImageQueueSfm(TestCamera(), scene.views, scene.pairs, options);
  ASSERT_EQ(summary.parts.size(), 1u);
  const Reconstruction& model = summary.parts[0].reconstruction;
  EXPECT_EQ(model.images().size(), 14u);
  EXPECT_TRUE(summary.unregistered.empty());
  EXPECT_GT(model.points3D().size(), 1000u);
  EXPECT_GT(summary.local_adjustments, 0);
  std::string error;
  EXPECT_TRUE(model.Check(&error)) << error;
  Reconstruction copy = model;
  EXPECT_LT(copy.UpdateReprojectionErrors(), 0.6);
  EXPECT_LT(MaxRotationErrorDeg(model, scene), 0.2);
  EXPECT_NEAR(model.camera(1).MeanFocalLength(), 600, 6);
}

TEST(ImageQueueSfmTest, StartsWithAWrongFocalLengthAndRefinesIt) {
  const SyntheticScene scene = MakeScene(ArcPoses(12, 7, -40), 3, 100, 2);
  Camera wrong = TestCamera();
  wrong.params[0] = 660;
  const ImageQueueSfmSummary summary =
      RunImageQueueSfm(wrong, scene.views, scene.pairs, {});
  ASSERT_EQ(summary.parts.size(), 1u);
  const Reconstruction& model = summary.parts[0].reconstruction;
  EXPECT_EQ(model.images().size(), 12u);
  EXPECT_NEAR(model.camera(1).MeanFocalLength(), 600, 12);
  EXPECT_LT(MaxRotationErrorDeg(model, scene), 0.5);
}

TEST(ImageQueueSfmTest, ABrokenSequenceYieldsItsParts) {
  const SyntheticScene scene = MakeScene(ArcPoses(12, 6, -40), 3, 5, 3);
  const ImageQueueSfmSummary summary =
      RunImageQueueSfm(TestCamera(), scene.views, scene.pairs, {});
  ASSERT_EQ(summary.parts.size(), 2u);
  EXPECT_EQ(summary.parts[0].name, "0");
  EXPECT_EQ(summary.parts[1].name, "1");
  EXPECT_EQ(summary.parts[0].reconstruction.images().size(), 6u);
  EXPECT_EQ(summary.parts[1].reconstruction.images().size(), 6u);
  EXPECT_EQ(summary.parts[0].last_image, "view105.png");
  EXPECT_EQ(summary.parts[1].first_image, "view106.png");
  EXPECT_LT(MaxRotationErrorDeg(summary.parts[1].reconstruction, scene), 0.3);
}

// templeRing's failure: a narrow field of view (f = 1520 px on 640 x 480)
// onto a small object, a small step between views and a 4 px threshold on
// the initial pair's essential matrix let the depth-reversed (Necker)
// solution win, and the whole model grew flipped. The tight default keeps
// it right.
TEST(ImageQueueSfmTest, NarrowFieldOfViewDoesNotStartFlipped) {
  const double focal = 1520;
  for (const auto& [step_deg, seed] : {std::pair<double, unsigned>{7.7, 2},
                                       std::pair<double, unsigned>{3.0, 1}}) {
    SCOPED_TRACE(StrCat("step ", step_deg, " seed ", seed));
    const SyntheticScene scene =
        MakeScene(ArcPoses(10, step_deg, -40), 3, 100, seed, focal, 0.2, 0.5);
    const ImageQueueSfmSummary summary =
        RunImageQueueSfm(TestCamera(focal), scene.views, scene.pairs, {});
    ASSERT_EQ(summary.parts.size(), 1u);
    EXPECT_EQ(summary.parts[0].reconstruction.images().size(), 10u);
    EXPECT_LT(MaxRotationErrorDeg(summary.parts[0].reconstruction, scene), 0.5);
    // The old thresholds reach the failure (so the scene does test it).
    ImageQueueSfmOptions loose;
    loose.init_max_error_px = 4;
    loose.max_reprojection_px = 4;
    const ImageQueueSfmSummary flipped =
        RunImageQueueSfm(TestCamera(focal), scene.views, scene.pairs, loose);
    ASSERT_FALSE(flipped.parts.empty());
    EXPECT_GT(MaxRotationErrorDeg(flipped.parts[0].reconstruction, scene), 90);
  }
}

TEST(ImageQueueSfmTest, GlobalAdjustmentsAsThePartGrowsFixAWrongFocalEarly) {
  // A long arc started 15 % off in focal length: refined only at the end,
  // the intrinsics and the bent structure settle in a worse minimum.
  const SyntheticScene scene = MakeScene(ArcPoses(30, 4, -60), 3, 100, 5);
  Camera wrong = TestCamera();
  wrong.params[0] = 690;
  ImageQueueSfmOptions growing;
  ImageQueueSfmOptions at_end;
  at_end.global_growth_ratio = 0;
  at_end.final_rounds = 1;
  double error_deg[2], focal_error[2];
  for (int i = 0; i < 2; ++i) {
    const ImageQueueSfmSummary summary = RunImageQueueSfm(
        wrong, scene.views, scene.pairs, i == 0 ? growing : at_end);
    ASSERT_EQ(summary.parts.size(), 1u);
    const Reconstruction& model = summary.parts[0].reconstruction;
    EXPECT_EQ(model.images().size(), 30u);
    error_deg[i] = MaxRotationErrorDeg(model, scene);
    focal_error[i] = std::abs(model.camera(1).MeanFocalLength() - 600);
    if (i == 0) {
      EXPECT_GT(summary.global_adjustments, 3);
    }
  }
  // Measured: 0.04 vs 0.44 px and 0.018 vs 0.026 degrees.
  EXPECT_LT(focal_error[0], 0.5 * focal_error[1]);
  EXPECT_LT(error_deg[0], 0.05);
  ImageQueueSfmOptions bad;
  bad.global_growth_ratio = 0.5;
  std::string message;
  EXPECT_FALSE(bad.Check(&message));
  EXPECT_NE(message.find("global-growth-ratio"), std::string::npos);
}

TEST(ImageQueueSfmTest, LooseIntermediateAdjustmentsEndAsAccurate) {
  // Local and growing-part adjustments stop at a looser tolerance; the
  // final ones are tight, so the model ends as accurate, with fewer solver
  // iterations.
  const SyntheticScene scene = MakeScene(ArcPoses(30, 4, -60), 3, 100, 6);
  Camera wrong = TestCamera();
  wrong.params[0] = 650;
  ImageQueueSfmOptions loose, tight;
  tight.intermediate_function_tolerance = kTightFunctionTolerance;
  const ImageQueueSfmSummary a =
      RunImageQueueSfm(wrong, scene.views, scene.pairs, loose);
  const ImageQueueSfmSummary b =
      RunImageQueueSfm(wrong, scene.views, scene.pairs, tight);
  ASSERT_EQ(a.parts.size(), 1u);
  ASSERT_EQ(b.parts.size(), 1u);
  EXPECT_EQ(a.parts[0].reconstruction.images().size(), 30u);
  const double loose_deg =
      MaxRotationErrorDeg(a.parts[0].reconstruction, scene);
  const double tight_deg =
      MaxRotationErrorDeg(b.parts[0].reconstruction, scene);
  EXPECT_LT(loose_deg, 0.05);
  EXPECT_NEAR(loose_deg, tight_deg, 0.005);
  EXPECT_LT(a.solver_iterations, b.solver_iterations);
  ImageQueueSfmOptions bad;
  bad.intermediate_function_tolerance = 0;
  std::string message;
  EXPECT_FALSE(bad.Check(&message));
  EXPECT_NE(message.find("tolerance"), std::string::npos);
  bad = ImageQueueSfmOptions();
  bad.final_function_tolerance = 1;
  EXPECT_FALSE(bad.Check(&message));
  EXPECT_NE(message.find("final-function-tolerance"), std::string::npos);
}

// The scene reconstructed with `options` (from the true camera) as one
// part, and that part's largest rotation error (180 when there is none).
double OnePartMaxRotationErrorDeg(const SyntheticScene& scene,
                                  const ImageQueueSfmOptions& options) {
  const ImageQueueSfmSummary summary =
      RunImageQueueSfm(TestCamera(), scene.views, scene.pairs, options);
  EXPECT_EQ(summary.parts.size(), 1u);
  return summary.parts.empty()
             ? 180.0
             : MaxRotationErrorDeg(summary.parts[0].reconstruction, scene);
}

// Keypoints found at coarse scales are less precise: weighting residuals
// by 1 / scale (the default) gives better poses than weighting them all
// the same, and 1 / sqrt(scale) lies between.
TEST(ImageQueueSfmTest, WeightingByDetectionScaleGivesBetterPoses) {
  const SyntheticScene scene =
      MakeScene(ArcPoses(20, 5, -50), 4, 100, 8, 600, 1, 0.3, true);
  auto error_deg = [&](double exponent) {
    ImageQueueSfmOptions options;
    options.scale_weight_exponent = exponent;
    return OnePartMaxRotationErrorDeg(scene, options);
  };
  const double unweighted = error_deg(0.0);
  const double square_root = error_deg(0.5);
  const double linear = error_deg(ImageQueueSfmOptions().scale_weight_exponent);
  EXPECT_LT(linear, 0.8 * unweighted)
      << linear << " vs " << square_root << " vs " << unweighted;
  EXPECT_LT(linear, square_root);
  ImageQueueSfmOptions bad;
  bad.scale_weight_exponent = -1;
  std::string message;
  EXPECT_FALSE(bad.Check(&message));
  EXPECT_NE(message.find("scale-weight-exponent"), std::string::npos);
}

TEST(ImageQueueSfmTest, ObservationsOffByAFewPixelsAreLeftOut) {
  // 8% of keypoints 3 px off: within 4 px they pull on the poses, within
  // 2 px (the default) they are left out (max rotation error 0.022 against
  // 0.044 degrees when written).
  const SyntheticScene scene =
      MakeScene(ArcPoses(20, 5, -50), 4, 100, 9, 600, 1, 0.3, false, 0.08, 3.0);
  auto error_deg = [&](double max_reprojection_px) {
    ImageQueueSfmOptions options;
    options.max_reprojection_px = max_reprojection_px;
    return OnePartMaxRotationErrorDeg(scene, options);
  };
  const double loose = error_deg(4.0);
  const double tight = error_deg(ImageQueueSfmOptions().max_reprojection_px);
  EXPECT_LT(tight, 0.8 * loose) << tight << " vs " << loose;
  ImageQueueSfmOptions bad;
  bad.registration_max_error_px = 0;
  std::string message;
  EXPECT_FALSE(bad.Check(&message));
  EXPECT_NE(message.find("pnp-error = 0"), std::string::npos);
}

TEST(ImageQueueSfmTest, RejectsBadInput) {
  const SyntheticScene scene = MakeScene(ArcPoses(3, 6, 0), 1, 100, 4);
  std::vector<SfmView> one = {scene.views[0]};
  EXPECT_THROW(RunImageQueueSfm(TestCamera(), one, {}, {}), Error);
  std::vector<SfmPairMatches> bad = {{0, 7, {}}};
  EXPECT_THROW(RunImageQueueSfm(TestCamera(), scene.views, bad, {}), Error);
  ImageQueueSfmOptions options;
  options.queue_step = 20;  // larger than the queue
  EXPECT_THROW(
      RunImageQueueSfm(TestCamera(), scene.views, scene.pairs, options),
      OptionError);
  // Views without any matches: nothing to reconstruct, but no crash.
  const ImageQueueSfmSummary summary =
      RunImageQueueSfm(TestCamera(), scene.views, {}, {});
  EXPECT_TRUE(summary.parts.empty());
  EXPECT_EQ(summary.unregistered.size(), 3u);
}

}  // namespace
}  // namespace ento3d
