#include "colmap_bridge/prior_pairs.h"

#include <cmath>

#include <gtest/gtest.h>

#include "core/error.h"

namespace ento3d {
namespace {

// `n` cameras on a ring of radius 1 looking at the origin, named v0..v(n-1).
Reconstruction Ring(int n) {
  Reconstruction model;
  Camera camera =
      Camera::FromFocalLength(CameraModelId::kSimplePinhole, 500, 640, 480);
  camera.camera_id = 1;
  model.AddCamera(camera);
  for (int i = 0; i < n; ++i) {
    const double a = 2 * M_PI * i / n;
    const Eigen::Vector3d centre(std::cos(a), std::sin(a), 0);
    const Eigen::Vector3d z = -centre, y(0, 0, 1), x = y.cross(z);
    Eigen::Matrix3d world_from_cam;
    world_from_cam << x, y, z;
    Image image;
    image.image_id = static_cast<image_t>(i + 1);
    image.name = StrCat("v", i);
    image.camera_id = 1;
    const Eigen::Quaterniond rotation(world_from_cam.transpose());
    image.cam_from_world = Rigid3(rotation, -(rotation * centre));
    model.AddImage(image);
  }
  return model;
}

TEST(PriorPairs, EachViewIsPairedWithItsRingNeighbours) {
  PriorPairOptions options;
  options.nearest = 2;
  const auto pairs = NearestViewPairs(Ring(12), {}, options);
  ASSERT_EQ(pairs.size(), 12u);  // a ring: each view with one on each side
  for (const auto& [a, b] : pairs) {
    const int i = std::stoi(a.substr(1)), j = std::stoi(b.substr(1));
    EXPECT_TRUE(std::abs(i - j) == 1 || std::abs(i - j) == 11) << a << b;
  }
}

TEST(PriorPairs, AngleLimitAndNamesRestrictThePairs) {
  PriorPairOptions options;
  options.nearest = 11;
  options.max_angle_deg = 31;  // neighbours 30 degrees apart only
  EXPECT_EQ(NearestViewPairs(Ring(12), {}, options).size(), 12u);
  const auto some = NearestViewPairs(Ring(12), {"v0", "v1", "v5"}, options);
  ASSERT_EQ(some.size(), 1u);
  EXPECT_EQ(some[0], std::make_pair(std::string("v0"), std::string("v1")));
  options.nearest = 0;
  EXPECT_THROW(NearestViewPairs(Ring(12), {}, options), OptionError);
}

}  // namespace
}  // namespace ento3d
