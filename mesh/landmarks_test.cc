#include "mesh/landmarks.h"

#include <random>

#include <gtest/gtest.h>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/test_util.h"

namespace ento3d {
namespace {

// Two (or more) cameras 100 mm from the origin looking at it.
Reconstruction MakeScene(int views) {
  Reconstruction scene;
  Camera camera =
      Camera::FromFocalLength(CameraModelId::kPinhole, 4000.0, 2000, 1500);
  camera.camera_id = 1;
  scene.AddCamera(camera);
  for (int k = 0; k < views; ++k) {
    const double angle = -0.3 + 0.6 * k / std::max(1, views - 1);
    const Eigen::Vector3d centre(100 * std::sin(angle), 0,
                                 -100 * std::cos(angle));
    // Camera +z toward the origin, +y down along world +y.
    const Eigen::Vector3d z = -centre.normalized();
    const Eigen::Vector3d y = Eigen::Vector3d::UnitY();
    const Eigen::Vector3d x = y.cross(z);
    Eigen::Matrix3d r;
    r.row(0) = x;
    r.row(1) = y;
    r.row(2) = z;
    Image image;
    image.image_id = k + 1;
    image.name = "view_" + std::to_string(k) + ".png";
    image.camera_id = 1;
    image.cam_from_world = Rigid3(Eigen::Quaterniond(r), -r * centre);
    scene.AddImage(image);
  }
  return scene;
}

std::vector<PixelObservation> Observe(const Reconstruction& scene,
                                      const Eigen::Vector3d& point,
                                      double noise = 0.0, uint32_t seed = 3) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> gauss(0.0, noise > 0 ? noise : 1.0);
  std::vector<PixelObservation> observations;
  for (const auto& [id, image] : scene.images()) {
    PixelObservation o;
    o.image_id = id;
    EXPECT_TRUE(scene.camera(1).Project(image.cam_from_world * point, &o.xy));
    if (noise > 0) o.xy += Eigen::Vector2d(gauss(rng), gauss(rng));
    observations.push_back(o);
  }
  return observations;
}

TEST(Landmarks, TwoViewsRecoverAKnownPoint) {
  const Reconstruction scene = MakeScene(2);
  const Eigen::Vector3d truth(1.2, -0.7, 2.5);
  const TriangulatedPoint p =
      TriangulateLandmark(scene, Observe(scene, truth), TriangulationOptions{});
  EXPECT_LT((p.xyz - truth).norm(), 1e-6);
  EXPECT_LT(p.mean_reprojection_error_px, 1e-6);
  EXPECT_NEAR(p.triangulation_angle_deg, 0.6 * 180 / M_PI, 1.0);
  // 1 px at 4000 px focal length and ~100 mm: ~0.025 mm laterally, more in
  // depth at a 34 degree baseline.
  const Eigen::Vector3d sigma = p.covariance.diagonal().cwiseSqrt();
  EXPECT_GT(sigma.minCoeff(), 0.005);
  EXPECT_LT(sigma.maxCoeff(), 0.2);
}

TEST(Landmarks, NoiseStaysWithinTheStatedUncertainty) {
  const Reconstruction scene = MakeScene(4);
  const Eigen::Vector3d truth(-0.5, 0.3, 0.8);
  TriangulationOptions options;
  options.pixel_sigma = 0.5;
  double chi2 = 0.0;
  const int trials = 40;
  for (int t = 0; t < trials; ++t) {
    const TriangulatedPoint p = TriangulateLandmark(
        scene, Observe(scene, truth, options.pixel_sigma, 10 + t), options);
    const Eigen::Vector3d e = p.xyz - truth;
    chi2 += e.dot(p.covariance.inverse() * e);
  }
  // The mean of a chi-square with 3 degrees of freedom is 3.
  EXPECT_NEAR(chi2 / trials, 3.0, 1.5);
}

TEST(Landmarks, PoseCovarianceInflatesTheUncertainty) {
  const Reconstruction scene = MakeScene(2);
  const auto observations = Observe(scene, {0, 0, 0});
  const TriangulatedPoint plain =
      TriangulateLandmark(scene, observations, TriangulationOptions{});
  std::map<image_t, PoseCovariance> covariances;
  for (const auto& [id, image] : scene.images()) {
    PoseCovariance c = PoseCovariance::Zero();
    c.diagonal() << 1e-6, 1e-6, 1e-6, 0.01, 0.01, 0.01;
    covariances[id] = c;
  }
  const TriangulatedPoint inflated = TriangulateLandmark(
      scene, observations, TriangulationOptions{}, covariances);
  EXPECT_GT(inflated.covariance.trace(), 2.0 * plain.covariance.trace());
}

TEST(Landmarks, ReadsAFileWithDistances) {
  const auto dir = testing::FreshTempDir("mesh_landmarks_file");
  const Reconstruction scene = MakeScene(3);
  const Eigen::Vector3d tail(2.0, 1.0, -1.0);
  std::string views;
  for (const PixelObservation& o : Observe(scene, tail)) {
    if (!views.empty()) views += ", ";
    views += StrCat("{\"image\": \"", scene.image(o.image_id).name,
                    "\", \"xy\": [", o.xy.x(), ", ", o.xy.y(), "]}");
  }
  WriteFileAtomically(dir / "landmarks.json",
                      StrCat("{\"landmarks\": [{\"name\": \"head\", \"xyz\": "
                             "[-1, 1, 3]}, {\"name\": \"tail\", \"views\": [",
                             views, "]}]}"));
  const LandmarkSet set = ReadLandmarks(dir / "landmarks.json", &scene);
  ASSERT_EQ(set.landmarks.size(), 2u);
  EXPECT_TRUE(set.landmarks[1].triangulated);
  ASSERT_EQ(set.distances.size(), 1u);
  EXPECT_NEAR(set.distances[0].distance_mm,
              (tail - Eigen::Vector3d(-1, 1, 3)).norm(), 1e-4);
  EXPECT_GT(set.distances[0].sigma_mm, 0.0);
  // Without a reconstruction, pixel landmarks cannot be read.
  EXPECT_THROW(ReadLandmarks(dir / "landmarks.json", nullptr), FormatError);
}

TEST(Landmarks, BadInputGivesClearErrors) {
  const Reconstruction scene = MakeScene(2);
  auto one = Observe(scene, {0, 0, 0});
  one.pop_back();
  EXPECT_THROW(TriangulateLandmark(scene, one, {}), Error);
  auto wrong = Observe(scene, {0, 0, 0});
  wrong[1].xy.y() += 200.0;  // not the same landmark (off the epipolar line)
  EXPECT_THROW(TriangulateLandmark(scene, wrong, {}), Error);
  auto unknown = Observe(scene, {0, 0, 0});
  unknown[0].image_id = 77;
  EXPECT_THROW(TriangulateLandmark(scene, unknown, {}), Error);
  auto same = Observe(scene, {0, 0, 0});
  same[1] = same[0];  // one view twice: parallel rays
  try {
    TriangulateLandmark(scene, same, {}, {}, "knee");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("knee: the viewing rays are nearly"),
              std::string::npos)
        << e.what();
  }
  const auto dir = testing::FreshTempDir("mesh_landmarks_bad");
  WriteFileAtomically(dir / "bad.json", "{\"landmarks\": [{\"name\": 3}]}");
  EXPECT_THROW(ReadLandmarks(dir / "bad.json", &scene), FormatError);
  WriteFileAtomically(dir / "syntax.json", "{\"landmarks\": [");
  EXPECT_THROW(ReadLandmarks(dir / "syntax.json", &scene), FormatError);
}

}  // namespace
}  // namespace ento3d
