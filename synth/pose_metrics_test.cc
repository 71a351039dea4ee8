#include "synth/pose_metrics.h"

#include <cmath>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "core/camera.h"
#include "core/error.h"

namespace ento3d {
namespace {

// Five cameras on a circle of radius 150 mm looking at the origin.
Reconstruction RingOfCameras(double focal_px = 1000.0) {
  Reconstruction r;
  Camera camera =
      Camera::FromFocalLength(CameraModelId::kPinhole, focal_px, 640, 480);
  camera.camera_id = 1;
  r.AddCamera(camera);
  for (int i = 0; i < 5; ++i) {
    const double a = 2.0 * M_PI * i / 5;
    const Eigen::Vector3d centre(150 * std::cos(a), 150 * std::sin(a),
                                 20.0 * i);
    // z towards the origin, x horizontal.
    const Eigen::Vector3d z = -centre.normalized();
    const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ()).normalized();
    Eigen::Matrix3d world_from_cam;
    world_from_cam << x, z.cross(x), z;
    const Eigen::Quaterniond cam_from_world(world_from_cam.transpose());
    Image image;
    image.image_id = i + 1;
    image.camera_id = 1;
    image.name = "view_" + std::to_string(i) + ".png";
    image.cam_from_world = Rigid3(cam_from_world, -(cam_from_world * centre));
    r.AddImage(image);
  }
  return r;
}

TEST(EvaluatePoses, KnownRotationAndTranslationErrors) {
  const Reconstruction truth = RingOfCameras();
  Reconstruction estimate = truth;
  Image& image = estimate.image(3);
  // Rotate the camera by 2 degrees about its own axis, keeping its centre;
  // move another camera by 0.5 mm.
  const Eigen::Vector3d centre = image.ProjectionCentre();
  image.cam_from_world.rotation =
      Eigen::AngleAxisd(2.0 * M_PI / 180, Eigen::Vector3d::UnitZ()) *
      image.cam_from_world.rotation;
  image.cam_from_world.translation = -(image.cam_from_world.rotation * centre);
  Image& moved = estimate.image(5);
  moved.cam_from_world.translation -=
      moved.cam_from_world.rotation * Eigen::Vector3d(0.3, 0.4, 0.0);
  const PoseMetrics m =
      EvaluatePoses(estimate, truth, {}, PoseMetricsOptions{});
  ASSERT_EQ(m.images.size(), 5u);
  EXPECT_NEAR(m.images[2].rotation_deg, 2.0, 1e-9);
  EXPECT_NEAR(m.images[2].centre_mm, 0.0, 1e-9);
  EXPECT_NEAR(m.images[4].rotation_deg, 0.0, 1e-6);
  EXPECT_NEAR(m.images[4].centre_mm, 0.5, 1e-9);
  EXPECT_NEAR(m.rotation_deg.max, 2.0, 1e-9);
  EXPECT_NEAR(m.rotation_deg.mean, 0.4, 1e-9);
  EXPECT_NEAR(m.centre_mm.median, 0.0, 1e-9);
  EXPECT_FALSE(m.aligned);
}

TEST(EvaluatePoses, Sim3AlignmentRemovesASimilarityExactly) {
  const Reconstruction truth = RingOfCameras();
  Reconstruction estimate = truth;
  Sim3 new_from_old;
  new_from_old.scale = 0.37;
  new_from_old.rotation = Eigen::Quaterniond(
      Eigen::AngleAxisd(1.1, Eigen::Vector3d(1, 2, 3).normalized()));
  new_from_old.translation = {12.0, -4.0, 7.5};
  estimate.Transform(new_from_old);
  const PoseMetrics unaligned =
      EvaluatePoses(estimate, truth, {}, PoseMetricsOptions{});
  EXPECT_GT(unaligned.centre_mm.mean, 10.0);
  PoseMetricsOptions options;
  options.align = true;
  const std::vector<Eigen::Vector3d> points = {
      {0, 0, 0}, {5, -3, 2}, {-4, 4, 8}};
  const PoseMetrics m = EvaluatePoses(estimate, truth, points, options);
  EXPECT_TRUE(m.aligned);
  EXPECT_NEAR(m.truth_from_estimate.scale, 1.0 / 0.37, 1e-9);
  EXPECT_LT(m.rotation_deg.max, 1e-6);
  EXPECT_LT(m.centre_mm.max, 1e-9);
  EXPECT_LT(m.reprojection_px.max, 1e-6);
  EXPECT_EQ(m.images[0].reprojected_points, 3u);
}

TEST(EvaluatePoses, ReprojectionErrorOfAWrongFocalLength) {
  const Reconstruction truth = RingOfCameras(1000.0);
  const Reconstruction estimate = RingOfCameras(1010.0);
  // View 0 sits at (150, 0, 0), looks along -x, its x axis is world +y: the
  // point is at normalised x = -0.1, so 0.1 * (1010 - 1000) = 1 px off.
  const std::vector<Eigen::Vector3d> points = {{0.0, -15.0, 0.0}};
  const PoseMetrics m =
      EvaluatePoses(estimate, truth, points, PoseMetricsOptions{});
  EXPECT_NEAR(m.images[0].reprojection_px, 1.0, 1e-9);
  EXPECT_NEAR(m.images[0].rotation_deg, 0.0, 1e-9);
}

// A point far outside the view, where the estimate's radial distortion
// (fitted to the image) diverges, does not count.
TEST(EvaluatePoses, ReprojectionLeavesOutPointsOutsideTheImage) {
  const Reconstruction truth = RingOfCameras();
  Reconstruction estimate = RingOfCameras();
  Camera& camera = estimate.camera(1);
  camera =
      Camera::FromFocalLength(CameraModelId::kSimpleRadial, 1000.0, 640, 480);
  camera.camera_id = 1;
  camera.params.back() = -0.001;
  // Both in front of view 0 (at (150, 0, 0), looking along -x): the first
  // at normalised x = -0.1 (in the image), the second at x = -10.
  const std::vector<Eigen::Vector3d> points = {{0.0, -15.0, 0.0},
                                               {140.0, -100.0, 0.0}};
  const PoseMetrics m =
      EvaluatePoses(estimate, truth, points, PoseMetricsOptions{});
  EXPECT_EQ(m.images[0].reprojected_points, 1u);
  // k = -0.001 at r = 0.1: 1000 * 0.1 * 0.001 * 0.01 = 1e-3 px.
  EXPECT_NEAR(m.images[0].reprojection_px, 1e-3, 1e-6);
}

TEST(EvaluatePoses, MatchesByNameAndListsMissingAndExtra) {
  const Reconstruction truth = RingOfCameras();
  Reconstruction estimate = RingOfCameras();
  estimate.image(2).name = "other.png";
  const PoseMetrics m =
      EvaluatePoses(estimate, truth, {}, PoseMetricsOptions{});
  EXPECT_EQ(m.images.size(), 4u);
  ASSERT_EQ(m.missing.size(), 1u);
  EXPECT_EQ(m.missing[0], "view_1.png");
  ASSERT_EQ(m.extra.size(), 1u);
  EXPECT_EQ(m.extra[0], "other.png");
  for (auto& [id, image] : estimate.images()) image.name = "x" + image.name;
  EXPECT_THROW(EvaluatePoses(estimate, truth, {}, PoseMetricsOptions{}), Error);
  PoseMetricsOptions options;
  options.min_align_images = 2;
  EXPECT_THROW(EvaluatePoses(truth, truth, {}, options), OptionError);
}

}  // namespace
}  // namespace ento3d
