#include "synth/render_view.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "core/rig_model.h"
#include "synth/mesh_distance.h"
#include "synth/scene_rig.h"

namespace ento3d {
namespace {

struct Scene {
  Specimen specimen = MakeSpecimen({});
  SpecimenRenderer renderer{specimen, {}};
};

const Scene& SharedScene() {
  static const Scene* scene = new Scene;
  return *scene;
}

RigConfig SmallRig(int width, int height, double perturb) {
  SynthRigOptions options;
  options.width = width;
  options.height = height;
  options.slices = 1;
  return PerturbRig(MakeSynthRig(options), perturb, 7);
}

struct DepthCheck {
  int pixels = 0;
  int interior_pixels = 0;  // fully covered: centre ray hit
  double interior_max_distance_mm = 0;
  double interior_max_reprojection_px = 0;
  double mean_distance_mm = 0;
  double max_distance_mm = 0;
  double p99_distance_mm = 0;
  double max_reprojection_px = 0;
  double p99_reprojection_px = 0;
};

// Back-projects every specimen pixel's depth through the pose and camera and
// measures its distance to the mesh and the reprojection of the foot point.
DepthCheck CheckDepth(const RenderedView& view, const Camera& camera,
                      const Rigid3& cam_from_world, const TriangleBvh& mesh,
                      double max_mm) {
  const Rigid3 world_from_cam = cam_from_world.Inverse();
  std::vector<double> distances, reprojections;
  DepthCheck check;
  for (int y = 0; y < view.depth.rows; ++y) {
    for (int x = 0; x < view.depth.cols; ++x) {
      const float depth = view.depth.at<float>(y, x);
      if (depth <= 0) continue;
      const Eigen::Vector2d pixel(x + 0.5, y + 0.5);
      const Eigen::Vector3d point =
          world_from_cam * (depth * camera.RayFromPixel(pixel));
      const MeshHit hit = mesh.Closest(point);
      const Eigen::Vector3d& foot = hit.closest_point;
      const double d = hit.distance <= max_mm
                           ? hit.distance
                           : std::numeric_limits<double>::infinity();
      distances.push_back(d);
      Eigen::Vector2d xy(1e9, 1e9);
      if (std::isfinite(d)) camera.Project(cam_from_world * foot, &xy);
      reprojections.push_back((xy - pixel).norm());
      check.mean_distance_mm += d;
      if (view.coverage.at<float>(y, x) == 1.0f) {
        ++check.interior_pixels;
        check.interior_max_distance_mm =
            std::max(check.interior_max_distance_mm, d);
        check.interior_max_reprojection_px =
            std::max(check.interior_max_reprojection_px, reprojections.back());
      }
    }
  }
  check.pixels = static_cast<int>(distances.size());
  if (distances.empty()) return check;
  check.mean_distance_mm /= check.pixels;
  auto percentile = [](std::vector<double> v, double q) {
    std::sort(v.begin(), v.end());
    return v[static_cast<size_t>(q * (v.size() - 1))];
  };
  check.max_distance_mm = *std::max_element(distances.begin(), distances.end());
  check.p99_distance_mm = percentile(distances, 0.99);
  check.max_reprojection_px =
      *std::max_element(reprojections.begin(), reprojections.end());
  check.p99_reprojection_px = percentile(reprojections, 0.99);
  return check;
}

// The key property of the renderer: true depth, back-projected through the
// true pose and camera, lands on the true mesh.
TEST(RenderViewTest, DepthBackProjectsOntoTheMesh) {
  const Scene& scene = SharedScene();
  const TriangleMesh mesh = scene.specimen.Mesh();
  const TriangleBvh distance(mesh);
  const RigModel rig(SmallRig(240, 180, 1.0));
  Camera camera = rig.MakeCamera();
  const double ground_px =
      rig.config().geometry.distance_mm / camera.MeanFocalLength();
  for (int index : {3, 27, 52}) {
    const Rigid3 pose = rig.CamFromWorld(rig.views()[index]);
    const RenderedView view = scene.renderer.Render(camera, pose);
    const DepthCheck check =
        CheckDepth(view, camera, pose, distance, ground_px);
    SCOPED_TRACE(rig.views()[index].name);
    EXPECT_GT(check.pixels, 1500);
    EXPECT_GT(check.interior_pixels, 0.7 * check.pixels);
    // Fully covered pixels: float precision (1/1000 pixel).
    EXPECT_LT(check.interior_max_distance_mm, 0.001 * ground_px);
    EXPECT_LT(check.interior_max_reprojection_px, 0.001);
    // Silhouette pixels, whose depth may come from a covered sub-sample
    // off the centre: within half a pixel.
    EXPECT_LT(check.mean_distance_mm, 0.02 * ground_px);
    EXPECT_LT(check.max_distance_mm, 0.5 * ground_px);
    EXPECT_LT(check.p99_reprojection_px, 0.5);
    EXPECT_LT(check.max_reprojection_px, 0.75);
  }
}

TEST(RenderViewTest, DepthLandsOnTheMeshThroughDistortion) {
  const Scene& scene = SharedScene();
  const TriangleMesh mesh = scene.specimen.Mesh();
  const TriangleBvh distance(mesh);
  RigConfig config = SmallRig(200, 150, 0.5);
  config.camera.model = "OPENCV";
  config.camera.distortion = {-0.2, 0.05, 0.002, -0.001};
  config.camera.principal_point_offset_px = {3.0, -2.0};
  const RigModel rig(config);
  const Camera camera = rig.MakeCamera();
  const double ground_px =
      config.geometry.distance_mm / camera.MeanFocalLength();
  const Rigid3 pose = rig.CamFromWorld(rig.views()[33]);
  const RenderedView view = scene.renderer.Render(camera, pose);
  const DepthCheck check = CheckDepth(view, camera, pose, distance, ground_px);
  EXPECT_GT(check.pixels, 800);
  EXPECT_GT(check.interior_pixels, 0.7 * check.pixels);
  EXPECT_LT(check.interior_max_distance_mm, 0.001 * ground_px);
  EXPECT_LT(check.interior_max_reprojection_px, 0.001);
  EXPECT_LT(check.mean_distance_mm, 0.02 * ground_px);
  EXPECT_LT(check.max_distance_mm, 0.5 * ground_px);
}

TEST(RenderViewTest, MaskLabelsAndDepthAgree) {
  const Scene& scene = SharedScene();
  const RigModel rig(SmallRig(200, 150, 0.0));
  const RenderedView view = scene.renderer.Render(
      rig.MakeCamera(), rig.CamFromWorld(rig.views()[25]));
  ASSERT_EQ(view.color.type(), CV_32FC3);
  int specimen = 0;
  for (int y = 0; y < view.mask.rows; ++y) {
    for (int x = 0; x < view.mask.cols; ++x) {
      const uint8_t m = view.mask.at<uint8_t>(y, x);
      ASSERT_TRUE(m == 0 || m == 255);
      const bool covered = m == 255;
      EXPECT_EQ(covered, view.depth.at<float>(y, x) > 0) << x << "," << y;
      EXPECT_EQ(covered, view.labels.at<uint8_t>(y, x) != 0) << x << "," << y;
      specimen += covered;
    }
  }
  EXPECT_GT(specimen, 1000);
  // The corners are background, in the background colour.
  const cv::Vec3f corner = view.color.at<cv::Vec3f>(0, 0);
  EXPECT_NEAR(corner[0], RenderOptions{}.background.x(), 1e-6);
  EXPECT_EQ(view.mask.at<uint8_t>(0, 0), 0);
}

TEST(RenderViewTest, ThinPartsAppearInTheLabels) {
  const Scene& scene = SharedScene();
  const RigModel rig(SmallRig(640, 480, 0.0));
  // A side view from above: legs, antennae and wings all visible.
  const RigView& view = rig.views()[2 * 20 + 5];
  const RenderedView out =
      scene.renderer.Render(rig.MakeCamera(), rig.CamFromWorld(view));
  int counts[5] = {0, 0, 0, 0, 0};
  for (int y = 0; y < out.labels.rows; ++y) {
    for (int x = 0; x < out.labels.cols; ++x) {
      const int label = out.labels.at<uint8_t>(y, x);
      ASSERT_LT(label, 5);
      ++counts[label];
    }
  }
  EXPECT_GT(counts[static_cast<int>(SpecimenPart::kBody)], 5000);
  // Six legs ~10 mm long and ~0.2 mm (2-4 px) thick at 0.054 mm per pixel.
  EXPECT_GT(counts[static_cast<int>(SpecimenPart::kLeg)], 1500);
  EXPECT_GT(counts[static_cast<int>(SpecimenPart::kAntenna)], 200);
  EXPECT_GT(counts[static_cast<int>(SpecimenPart::kWing)], 3000);
}

TEST(RenderViewTest, RenderingIsDeterministic) {
  const Scene& scene = SharedScene();
  const RigModel rig(SmallRig(160, 120, 1.0));
  const Camera camera = rig.MakeCamera();
  const Rigid3 pose = rig.CamFromWorld(rig.views()[11]);
  const RenderedView a = scene.renderer.Render(camera, pose);
  const RenderedView b = scene.renderer.Render(camera, pose);
  EXPECT_EQ(cv::norm(a.color, b.color, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(a.depth, b.depth, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(a.mask, b.mask, cv::NORM_INF), 0.0);
  // A new renderer of a specimen from the same seed renders the same.
  const Specimen again = MakeSpecimen({});
  const SpecimenRenderer renderer(again, {});
  const RenderedView c = renderer.Render(camera, pose);
  EXPECT_EQ(cv::norm(a.color, c.color, cv::NORM_INF), 0.0);
}

TEST(RenderViewTest, AntiAliasingSoftensSilhouettes) {
  const Scene& scene = SharedScene();
  RenderOptions aliased;
  aliased.supersampling = 1;
  const SpecimenRenderer plain(scene.specimen, aliased);
  const RigModel rig(SmallRig(160, 120, 0.0));
  const Camera camera = rig.MakeCamera();
  const Rigid3 pose = rig.CamFromWorld(rig.views()[25]);
  const RenderedView smooth = scene.renderer.Render(camera, pose);
  const RenderedView hard = plain.Render(camera, pose);
  EXPECT_GT(smooth.rays, hard.rays);
  // Supersampled colours differ from single-sample ones only near edges.
  cv::Mat diff;
  cv::absdiff(smooth.color, hard.color, diff);
  cv::Mat gray;
  cv::transform(diff, gray, cv::Matx13f(1, 1, 1));
  EXPECT_GT(cv::countNonZero(gray > 1e-4), 100);
  EXPECT_LT(cv::countNonZero(gray > 1e-4), cv::countNonZero(smooth.mask));
}

// Outline coverage against a reference rendered at 4x the resolution with
// 8 x 8 samples and area-averaged down (1024 samples per pixel): 8 x 8
// samples estimate it markedly better than the default 3 x 3 (the error
// the stacking bench's true images had at every outline pixel).
TEST(RenderViewTest, MoreSamplesGiveTheOutlineCoverageMoreExactly) {
  const Scene& scene = SharedScene();
  RenderOptions fine;
  fine.supersampling = 8;
  const SpecimenRenderer fine_renderer(scene.specimen, fine);
  const RigModel small_rig(SmallRig(160, 120, 0.0));
  const RigModel large_rig(SmallRig(640, 480, 0.0));
  const Rigid3 pose = small_rig.CamFromWorld(small_rig.views()[25]);
  ASSERT_LT((large_rig.CamFromWorld(large_rig.views()[25]).translation -
             pose.translation)
                .norm(),
            1e-9);
  cv::Mat reference;
  cv::resize(fine_renderer.Render(large_rig.MakeCamera(), pose).coverage,
             reference, cv::Size(160, 120), 0, 0, cv::INTER_AREA);
  const Camera camera = small_rig.MakeCamera();
  auto rms_error = [&](const cv::Mat& coverage) {
    double sum = 0;
    int count = 0;
    for (int y = 0; y < reference.rows; ++y) {
      for (int x = 0; x < reference.cols; ++x) {
        const float r = reference.at<float>(y, x);
        if (r < 0.05f || r > 0.95f) continue;  // not an outline pixel
        const double e = coverage.at<float>(y, x) - r;
        sum += e * e;
        ++count;
      }
    }
    EXPECT_GT(count, 100);
    return std::sqrt(sum / std::max(count, 1));
  };
  const double error3 = rms_error(scene.renderer.Render(camera, pose).coverage);
  const double error8 = rms_error(fine_renderer.Render(camera, pose).coverage);
  EXPECT_LT(error8, 0.6 * error3) << "3x3: " << error3 << ", 8x8: " << error8;
}

TEST(RenderViewTest, EmptyViewIsAllBackground) {
  const Scene& scene = SharedScene();
  const RigModel rig(SmallRig(64, 48, 0.0));
  // Look away from the specimen.
  Rigid3 pose = rig.CamFromWorld(rig.views()[0]);
  pose.translation.z() = -50.0;
  const RenderedView view = scene.renderer.Render(rig.MakeCamera(), pose);
  EXPECT_EQ(cv::countNonZero(view.mask), 0);
  EXPECT_EQ(cv::countNonZero(view.depth), 0);
}

TEST(RenderViewTest, RejectsBadOptionsAndCameras) {
  std::string error;
  RenderOptions options;
  EXPECT_TRUE(options.Check(&error));
  options.supersampling = 0;
  EXPECT_FALSE(options.Check(&error));
  EXPECT_NE(error.find("supersampling"), std::string::npos);
  options = RenderOptions{};
  options.background.x() = 2;
  EXPECT_FALSE(options.Check(&error));
  options = RenderOptions{};
  options.max_layers = 0;
  EXPECT_FALSE(options.Check(&error));
  EXPECT_THROW(SpecimenRenderer(SharedScene().specimen, options), OptionError);
  Camera broken;
  EXPECT_THROW(SharedScene().renderer.Render(broken, Rigid3()), OptionError);
}

}  // namespace
}  // namespace ento3d
