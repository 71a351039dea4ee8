#include "synth/scene_sequence.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "core/image_io.h"
#include "core/test_util.h"
#include "synth/render_view.h"
#include "synth/sequence_folder.h"
#include "synth/truth_io.h"

namespace ento3d {
namespace {

SequenceSceneOptions SmallScene() {
  SequenceSceneOptions o;
  o.ground_step_mm = 5.0;  // coarse: fast to build
  o.pebbles = 6;
  return o;
}

TEST(CameraPathTest, CirclesTheSpecimenAndLooksAtIt) {
  CameraPathOptions o;
  o.images = 36;
  const Camera camera = MakePathCamera(o);
  const std::vector<Rigid3> poses = MakeCameraPath(o);
  ASSERT_EQ(poses.size(), 36u);
  EXPECT_DOUBLE_EQ(camera.MeanFocalLength(), 1.1 * o.width);
  double turned = 0;
  for (size_t i = 0; i < poses.size(); ++i) {
    // The specimen (origin) is in front, near the centre: only the
    // hand-held jitter moves it.
    const Eigen::Vector3d origin = poses[i].translation;
    ASSERT_GT(origin.z(), 0);
    const Eigen::Vector2d xy = camera.ImgFromCam(origin.head<2>() / origin.z());
    EXPECT_NEAR(xy.x(), o.width / 2.0, 0.06 * o.width) << i;
    EXPECT_NEAR(xy.y(), o.height / 2.0, 0.06 * o.width) << i;
    // Above the ground, at the orbit's distance.
    const Eigen::Vector3d c = poses[i].Centre();
    EXPECT_GT(c.z(), o.height_mm - o.height_wave_mm - 2 * o.jitter_mm);
    EXPECT_NEAR(c.head<2>().norm(), o.orbit_radius_mm, 2 * o.jitter_mm);
    const Eigen::Vector3d next = poses[(i + 1) % poses.size()].Centre();
    turned += std::atan2(c.x() * next.y() - c.y() * next.x(),
                         c.head<2>().dot(next.head<2>()));
  }
  EXPECT_NEAR(turned, 2 * 3.14159265358979, 0.05);  // once around
}

// Where the optical axis of `pose` meets the plane z = 0.
Eigen::Vector3d AxisOnGround(const Rigid3& pose) {
  const Eigen::Vector3d c = pose.Centre();
  const Eigen::Vector3d axis =
      pose.rotation.inverse() * Eigen::Vector3d::UnitZ();
  return c - (c.z() / axis.z()) * axis;
}

TEST(CameraPathTest, OverflightFliesStripsOverTheGroundLookingDownAhead) {
  CameraPathOptions o;
  o.kind = CameraPathKind::kOverflight;
  o.images = 60;
  o.strips = 3;
  const Camera camera = MakePathCamera(o);
  const std::vector<Rigid3> poses = MakeCameraPath(o);
  ASSERT_EQ(poses.size(), 60u);
  const double pitch = o.pitch_deg * 3.14159265358979 / 180;
  for (size_t i = 0; i < poses.size(); ++i) {
    const Eigen::Vector3d c = poses[i].Centre();
    // Strip i / 20, at its y, flown back and forth along x.
    const int strip = static_cast<int>(i) / 20;
    EXPECT_NEAR(c.y(), (strip - 1) * o.strip_spacing_mm, o.jitter_mm) << i;
    EXPECT_LE(std::abs(c.x()), o.strip_length_mm / 2 + o.jitter_mm) << i;
    EXPECT_GT(c.z(), o.height_mm - o.height_wave_mm - o.jitter_mm) << i;
    // Looking down, pitched toward +x (within the hand-held jitter).
    const Eigen::Vector3d axis =
        poses[i].rotation.inverse() * Eigen::Vector3d::UnitZ();
    EXPECT_NEAR(std::acos(-axis.z()), pitch, 0.06) << i;
    EXPECT_GT(axis.x(), 0) << i;
    if (i + 1 == poses.size()) continue;
    const Eigen::Vector3d d = poses[i + 1].Centre() - c;
    if ((i + 1) % 20 == 0) {
      // The turn: the next strip starts beside this one's end.
      EXPECT_NEAR(d.y(), o.strip_spacing_mm, 2 * o.jitter_mm) << i;
      EXPECT_LT(std::abs(d.x()), 2 * o.jitter_mm) << i;
    } else {
      EXPECT_NEAR(std::abs(d.x()), o.strip_length_mm / 19, 2 * o.jitter_mm)
          << i;
      EXPECT_GT(d.x() * (strip % 2 == 0 ? 1 : -1), 0) << i;
    }
    // Consecutive images see the same ground: along a strip, this one's
    // centre of view is inside the next image; at the turn, the ground
    // halfway between their centres of view is inside both.
    const Eigen::Vector3d seen =
        (i + 1) % 20 == 0
            ? 0.5 * (AxisOnGround(poses[i]) + AxisOnGround(poses[i + 1]))
            : AxisOnGround(poses[i]);
    for (const size_t k : {i, i + 1}) {
      const Eigen::Vector3d in_cam = poses[k] * seen;
      ASSERT_GT(in_cam.z(), 0) << i;
      const Eigen::Vector2d xy =
          camera.ImgFromCam(in_cam.head<2>() / in_cam.z());
      EXPECT_TRUE(xy.x() > 0 && xy.x() < o.width && xy.y() > 0 &&
                  xy.y() < o.height)
          << i << " in " << k << ": " << xy.transpose();
    }
  }
  // The flight passes over the specimen: some image sees the origin.
  bool seen = false;
  for (const Rigid3& pose : poses) {
    const Eigen::Vector3d origin = pose.translation;
    if (origin.z() <= 0) continue;
    const Eigen::Vector2d xy = camera.ImgFromCam(origin.head<2>() / origin.z());
    seen = seen ||
           (xy.x() > 0 && xy.x() < o.width && xy.y() > 0 && xy.y() < o.height);
  }
  EXPECT_TRUE(seen);
  EXPECT_EQ(ParseCameraPathKind(CameraPathKindName(o.kind)), o.kind);
  EXPECT_THROW(ParseCameraPathKind("spiral"), OptionError);
  o.pitch_deg = 70;  // would look at the horizon
  std::string error;
  EXPECT_FALSE(o.Check(&error));
  EXPECT_NE(error.find("pitch"), std::string::npos);
}

TEST(SequenceSceneTest, TheSpecimenStandsOnTexturedGroundSeenEdgeToEdge) {
  const Specimen scene = MakeSequenceScene(SmallScene());
  ASSERT_EQ(scene.primitives.back().name, "pebble_5");
  const SpecimenPrimitive* ground = nullptr;
  float lowest_specimen = 0;
  for (const SpecimenPrimitive& p : scene.primitives) {
    if (p.name == "ground") ground = &p;
    if (p.name == "ground" || p.name.rfind("pebble_", 0) == 0) continue;
    for (const Eigen::Vector3f& v : p.mesh.vertices)
      lowest_specimen = std::min(lowest_specimen, v.z());
  }
  ASSERT_NE(ground, nullptr);
  // Flat under the specimen, at its lowest point (the tarsi).
  for (const Eigen::Vector3f& v : ground->mesh.vertices)
    if (v.head<2>().norm() < 5) {
      EXPECT_NEAR(v.z(), lowest_specimen, 0.02f);
    }

  RenderOptions render;
  render.supersampling = 1;
  const SpecimenRenderer renderer(scene, render);
  // Both paths, the over-flight's first and last images at its far ends.
  for (const CameraPathKind kind :
       {CameraPathKind::kOrbit, CameraPathKind::kOverflight}) {
    CameraPathOptions path;
    path.kind = kind;
    path.images = 4;
    // Large enough that the ground's dots, seen from above, are resolved.
    path.width = 160;
    path.height = 120;
    const Camera camera = MakePathCamera(path);
    for (const Rigid3& pose : MakeCameraPath(path)) {
      const RenderedView view = renderer.Render(camera, pose);
      // No background anywhere: the ground fills the frame.
      EXPECT_EQ(cv::countNonZero(view.mask), view.mask.rows * view.mask.cols);
      // Textured: neighbouring pixels differ clearly.
      cv::Mat grey, laplacian;
      cv::cvtColor(view.color, grey, cv::COLOR_RGB2GRAY);
      cv::Laplacian(grey, laplacian, CV_32F);
      cv::Scalar mean, stddev;
      cv::meanStdDev(laplacian, mean, stddev);
      EXPECT_GT(stddev[0], 0.02);
    }
  }
}

TEST(SequenceSceneTest, RejectsBadOptions) {
  SequenceSceneOptions scene;
  scene.pebbles = 41;  // the renderer holds at most 64 primitives
  std::string error;
  EXPECT_FALSE(scene.Check(&error));
  EXPECT_NE(error.find("pebbles"), std::string::npos);
  EXPECT_THROW(MakeSequenceScene(scene), OptionError);
  CameraPathOptions path;
  path.images = 1;
  EXPECT_FALSE(path.Check(&error));
  EXPECT_NE(error.find("images = 1"), std::string::npos);
  path = {};
  path.height_wave_mm = path.height_mm + 1;  // would go under the ground
  EXPECT_THROW(MakeCameraPath(path), OptionError);
}

TEST(SequenceFolderTest, WritesImagesAndTruth) {
  const auto folder = testing::FreshTempDir("sequence_folder");
  SynthSequenceOptions options;
  options.scene = SmallScene();
  options.path.images = 3;
  options.path.width = 64;
  options.path.height = 48;
  options.render.supersampling = 1;
  const SynthSequenceSummary summary = WriteSyntheticSequence(options, folder);
  EXPECT_EQ(summary.images, 3);
  for (const char* name : {"img_000", "img_001", "img_002"}) {
    const cv::Mat image =
        ReadImage(folder / "images" / (std::string(name) + ".png"));
    EXPECT_EQ(image.cols, 64);
    EXPECT_TRUE(std::filesystem::exists(folder / "truth" / "depth" /
                                        (std::string(name) + ".pfm")));
  }
  const Reconstruction truth = ReadPosesJson(folder / "truth" / "poses.json");
  ASSERT_EQ(truth.images().size(), 3u);
  EXPECT_EQ(truth.images().begin()->second.name, "img_000.png");
  EXPECT_TRUE(std::filesystem::exists(folder / "truth" / "mesh.ply"));
  // A second run refuses the non-empty folder.
  EXPECT_THROW(WriteSyntheticSequence(options, folder), FileError);
}

}  // namespace
}  // namespace ento3d
