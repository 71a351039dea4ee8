#include "daisy_mvs/view_depth.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "core/camera.h"

namespace ento3d {
namespace {

constexpr int kSize = 60;

// A pinhole view (focal 500 px, principal point at the centre) of the plane
// n . X = d with n = normalise(0.3, -0.2, -1) (facing the camera), at
// stride 1; `valid(r, c)` says which samples hold a depth.
struct PlaneView {
  Camera camera =
      Camera::FromFocalLength(CameraModelId::kPinhole, 500.0, kSize, kSize);
  Eigen::Vector3d normal = Eigen::Vector3d(0.3, -0.2, -1.0).normalized();
  ViewDepth depth;
};

template <typename Valid>
PlaneView MakePlaneView(Valid valid) {
  PlaneView view;
  const double d = -100.0;  // the plane passes through z = 100 on the axis
  view.depth.depth = cv::Mat::zeros(kSize, kSize, CV_32F);
  for (int r = 0; r < kSize; ++r)
    for (int c = 0; c < kSize; ++c) {
      if (!valid(r, c)) continue;
      const Eigen::Vector3d ray =
          view.camera.RayFromPixel(Eigen::Vector2d(c + 0.5, r + 0.5));
      // The depth map holds the ray parameter: X = ray * depth.
      view.depth.depth.at<float>(r, c) =
          static_cast<float>(d / view.normal.dot(ray));
    }
  ComputeDepthNormals(view.camera, &view.depth);
  return view;
}

double AngleToPlaneDeg(const PlaneView& view, int r, int c) {
  const cv::Vec3f n = view.depth.normal.at<cv::Vec3f>(r, c);
  const Eigen::Vector3d got(n[0], n[1], n[2]);
  if (got.norm() == 0) return 180.0;
  return std::acos(std::clamp(got.normalized().dot(view.normal), -1.0, 1.0)) *
         180.0 / M_PI;
}

TEST(DepthNormals, AFullPlaneGivesItsNormalFacingTheCamera) {
  const PlaneView view = MakePlaneView([](int, int) { return true; });
  for (int r : {0, 17, 30, 59})
    for (int c : {0, 23, 30, 59})
      EXPECT_LT(AngleToPlaneDeg(view, r, c), 0.01) << r << "," << c;
}

// Samples with no direct neighbour in a row or a column (a checkerboard, as
// on a leg two or three samples wide at a stride): the plane through the
// samples around gives the normal that the differences cannot.
TEST(DepthNormals, SamplesWithoutRowOrColumnNeighboursGetThePlaneFit) {
  const PlaneView view =
      MakePlaneView([](int r, int c) { return (r + c) % 2 == 0; });
  for (int r : {0, 17, 30, 59})
    for (int c : {1, 23, 31, 59}) {
      if ((r + c) % 2 != 0) continue;
      EXPECT_LT(AngleToPlaneDeg(view, r, c), 0.01) << r << "," << c;
    }
  // A diagonal streak two samples wide has row neighbours only in part.
  const PlaneView streak =
      MakePlaneView([](int r, int c) { return c == r || c == r + 1; });
  for (int r = 0; r < kSize - 1; ++r)
    EXPECT_LT(AngleToPlaneDeg(streak, r, r), 0.01) << r;
}

TEST(DepthNormals, ACollinearStreakOrALoneSampleHasNone) {
  // One sample wide: the points lie on a line, which defines no plane.
  const PlaneView line = MakePlaneView([](int, int c) { return c == 30; });
  EXPECT_EQ(AngleToPlaneDeg(line, 30, 30), 180.0);
  const PlaneView lone =
      MakePlaneView([](int r, int c) { return r == 30 && c == 30; });
  EXPECT_EQ(AngleToPlaneDeg(lone, 30, 30), 180.0);
  // No depth, no normal.
  EXPECT_EQ(AngleToPlaneDeg(lone, 10, 10), 180.0);
}

}  // namespace
}  // namespace ento3d
