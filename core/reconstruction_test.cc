#include "core/reconstruction.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "core/rig_model.h"

namespace ento3d {
namespace {

// Two rig views looking at a few points, with exact observations.
Reconstruction TwoViewScene() {
  RigConfig config;
  config.camera.model = "PINHOLE";
  config.camera.width = 640;
  config.camera.height = 480;
  config.camera.pixel_size_mm = 0.04;
  config.acquisition.tilts_deg = {0};
  config.acquisition.pan_count = 2;
  Reconstruction scene = RigModel(config).MakeReconstruction(0);
  const std::vector<Eigen::Vector3d> points = {
      {0, 0, 0}, {1, 2, 3}, {-2, 1, -1}};
  for (const Eigen::Vector3d& x : points) {
    Point3D point;
    point.xyz = x;
    for (auto& [id, image] : scene.images()) {
      Eigen::Vector2d xy;
      EXPECT_TRUE(
          scene.camera(image.camera_id).Project(image.cam_from_world * x, &xy));
      image.points2D.push_back({xy, kInvalidPoint3DId});
      point.track.push_back(
          {id, static_cast<point2D_t>(image.points2D.size() - 1)});
    }
    scene.AddPoint3D(point);
  }
  return scene;
}

TEST(Reconstruction, TracksLinkBothWays) {
  const Reconstruction scene = TwoViewScene();
  std::string error;
  EXPECT_TRUE(scene.Check(&error)) << error;
  EXPECT_EQ(scene.points3D().size(), 3u);
  EXPECT_EQ(scene.NumObservations(), 6u);
  EXPECT_TRUE(scene.image(1).points2D[0].HasPoint3D());
}

TEST(Reconstruction, ExactObservationsHaveZeroError) {
  Reconstruction scene = TwoViewScene();
  EXPECT_NEAR(scene.UpdateReprojectionErrors(), 0.0, 1e-9);
  scene.image(2).points2D[1].xy += Eigen::Vector2d(3, 4);
  // One of six observations is off by 5 px.
  EXPECT_NEAR(scene.UpdateReprojectionErrors(), 5.0 / 6.0, 1e-9);
}

TEST(Reconstruction, DeletePointUnlinksObservations) {
  Reconstruction scene = TwoViewScene();
  const point3D_t id = scene.points3D().begin()->first;
  scene.DeletePoint3D(id);
  EXPECT_FALSE(scene.HasPoint3D(id));
  EXPECT_FALSE(scene.image(1).points2D[0].HasPoint3D());
  std::string error;
  EXPECT_TRUE(scene.Check(&error)) << error;
}

TEST(Reconstruction, RejectsDanglingReferences) {
  Reconstruction scene = TwoViewScene();
  Image orphan;
  orphan.image_id = 99;
  orphan.camera_id = 42;
  EXPECT_THROW(scene.AddImage(orphan), Error);
  Point3D point;
  point.track.push_back({1, 1000});
  EXPECT_THROW(scene.AddPoint3D(point), Error);
  EXPECT_THROW(scene.AddCamera(scene.camera(1)), Error);
  EXPECT_THROW(scene.image(12345), Error);
}

TEST(Reconstruction, SimilarityKeepsReprojection) {
  Reconstruction scene = TwoViewScene();
  Sim3 sim3;
  sim3.scale = 0.001;
  sim3.rotation =
      Eigen::Quaterniond(Eigen::AngleAxisd(1.0, Eigen::Vector3d::UnitX()));
  sim3.translation = Eigen::Vector3d(5, 6, 7);
  scene.Transform(sim3);
  EXPECT_NEAR(scene.UpdateReprojectionErrors(), 0.0, 1e-6);
  EXPECT_EQ(scene.FindImageByName("t0_p01.png"), 2u);
  EXPECT_EQ(scene.FindImageByName("nope.png"), kInvalidImageId);
}

}  // namespace
}  // namespace ento3d
