#include "core/camera.h"

#include <gtest/gtest.h>

#include "core/error.h"

namespace ento3d {
namespace {

Camera MakeCamera(CameraModelId id) {
  Camera camera = Camera::FromFocalLength(id, 800.0, 640, 480);
  camera.camera_id = 1;
  // Give every model non-trivial parameters: distinct fx/fy where it has
  // them, an off-centre principal point, and mild distortion.
  VisitCameraModel(id, [&](auto m) {
    using Model = decltype(m);
    camera.params[Model::kFocalIndices[1]] =
        Model::kFocalIndices[0] == Model::kFocalIndices[1] ? 800.0 : 810.0;
    camera.params[Model::kPrincipalIndices[0]] = 322.5;
    camera.params[Model::kPrincipalIndices[1]] = 238.0;
    const double extra[] = {-0.08, 0.02, 0.001,  -0.0015,
                            0.003, 0.01, -0.004, 0.002};
    for (int i = Model::kExtraOffset; i < Model::kNumParams; ++i) {
      camera.params[i] = extra[i - Model::kExtraOffset];
    }
  });
  return camera;
}

TEST(CameraModels, IdsAndNamesMatchColmap) {
  EXPECT_EQ(CameraModelIdFromName("SIMPLE_PINHOLE"),
            CameraModelId::kSimplePinhole);
  EXPECT_EQ(static_cast<int>(CameraModelIdFromName("PINHOLE")), 1);
  EXPECT_EQ(static_cast<int>(CameraModelIdFromName("SIMPLE_RADIAL")), 2);
  EXPECT_EQ(static_cast<int>(CameraModelIdFromName("RADIAL")), 3);
  EXPECT_EQ(static_cast<int>(CameraModelIdFromName("OPENCV")), 4);
  EXPECT_EQ(static_cast<int>(CameraModelIdFromName("OPENCV_FISHEYE")), 5);
  EXPECT_EQ(static_cast<int>(CameraModelIdFromName("FULL_OPENCV")), 6);
  EXPECT_EQ(CameraModelIdFromName("NO_SUCH_MODEL"), CameraModelId::kInvalid);
  EXPECT_EQ(CameraModelNumParams(CameraModelId::kOpenCV), 8);
  EXPECT_EQ(CameraModelNumParams(CameraModelId::kRadial), 5);
  EXPECT_EQ(CameraModelName(CameraModelId::kSimpleRadial), "SIMPLE_RADIAL");
}

TEST(CameraModels, PinholeProjectsByHand) {
  Camera camera =
      Camera::FromFocalLength(CameraModelId::kPinhole, 500, 640, 480);
  camera.params = {500, 520, 320, 240};
  Eigen::Vector2d xy;
  ASSERT_TRUE(camera.Project(Eigen::Vector3d(1, -2, 10), &xy));
  EXPECT_NEAR(xy.x(), 320 + 500 * 0.1, 1e-12);
  EXPECT_NEAR(xy.y(), 240 - 520 * 0.2, 1e-12);
  EXPECT_FALSE(camera.Project(Eigen::Vector3d(1, 1, -1), &xy));
}

TEST(CameraModels, SimpleRadialDistortsByHand) {
  Camera camera =
      Camera::FromFocalLength(CameraModelId::kSimpleRadial, 1000, 100, 100);
  camera.params = {1000, 50, 50, 0.1};
  // u = 0.2, v = 0: r^2 = 0.04, factor 1 + 0.1 * 0.04 = 1.004.
  const Eigen::Vector2d xy = camera.ImgFromCam(Eigen::Vector2d(0.2, 0.0));
  EXPECT_NEAR(xy.x(), 50 + 1000 * 0.2 * 1.004, 1e-9);
  EXPECT_NEAR(xy.y(), 50, 1e-12);
  EXPECT_TRUE(camera.HasDistortion());
  camera.params[3] = 0.0;
  EXPECT_FALSE(camera.HasDistortion());
  EXPECT_FALSE(Camera::FromFocalLength(CameraModelId::kPinhole, 500, 640, 480)
                   .HasDistortion());
}

class CameraModelRoundTrip : public ::testing::TestWithParam<CameraModelId> {};

TEST_P(CameraModelRoundTrip, ImgFromCamInvertsCamFromImg) {
  const Camera camera = MakeCamera(GetParam());
  std::string error;
  ASSERT_TRUE(camera.Check(&error)) << error;
  for (double x = 5; x < 640; x += 47.3) {
    for (double y = 3; y < 480; y += 39.1) {
      const Eigen::Vector2d xy(x, y);
      const Eigen::Vector2d back = camera.ImgFromCam(camera.CamFromImg(xy));
      EXPECT_NEAR((back - xy).norm(), 0.0, 1e-6)
          << camera.ModelName() << " at " << x << "," << y;
    }
  }
}

TEST_P(CameraModelRoundTrip, DistortInvertsUndistort) {
  const Camera camera = MakeCamera(GetParam());
  for (double u = -0.35; u <= 0.35; u += 0.07) {
    for (double v = -0.3; v <= 0.3; v += 0.06) {
      const Eigen::Vector2d uv(u, v);
      EXPECT_NEAR((camera.Undistort(camera.Distort(uv)) - uv).norm(), 0.0,
                  1e-9);
    }
  }
}

TEST_P(CameraModelRoundTrip, RayThroughPixelProjectsBack) {
  const Camera camera = MakeCamera(GetParam());
  const Eigen::Vector2d xy(101.25, 377.5);
  const Eigen::Vector3d point = camera.RayFromPixel(xy) * 23.0;
  Eigen::Vector2d projected;
  ASSERT_TRUE(camera.Project(point, &projected));
  EXPECT_NEAR((projected - xy).norm(), 0.0, 1e-6);
}

INSTANTIATE_TEST_SUITE_P(
    AllModels, CameraModelRoundTrip,
    ::testing::Values(CameraModelId::kSimplePinhole, CameraModelId::kPinhole,
                      CameraModelId::kSimpleRadial, CameraModelId::kRadial,
                      CameraModelId::kOpenCV, CameraModelId::kOpenCVFisheye,
                      CameraModelId::kFullOpenCV));

TEST(CameraModels, CheckRejectsBadCameras) {
  Camera camera =
      Camera::FromFocalLength(CameraModelId::kPinhole, 500, 640, 480);
  std::string error;
  EXPECT_TRUE(camera.Check(&error));
  camera.params.pop_back();
  EXPECT_FALSE(camera.Check(&error));
  EXPECT_NE(error.find("takes 4 parameters"), std::string::npos) << error;
  camera = Camera::FromFocalLength(CameraModelId::kPinhole, 500, 0, 480);
  EXPECT_FALSE(camera.Check(&error));
  camera = Camera::FromFocalLength(CameraModelId::kPinhole, -5, 640, 480);
  EXPECT_FALSE(camera.Check(&error));
  EXPECT_THROW(camera.CheckOrThrow("test"), OptionError);
}

}  // namespace
}  // namespace ento3d
