#include "daisy_mvs/depth_consistency.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace ento3d {
namespace {

constexpr int kSize = 100;
constexpr double kFocal = 100.0;

// The slanted plane z = 10 + 0.2 x (world), seen by view 0 at the origin and
// view 1 one unit to the right, both looking along +z.
double PlaneDepth(const MvsView& view, double px, double py) {
  const Eigen::Vector3d ray = view.camera.RayFromPixel({px, py});
  const Eigen::Vector3d centre = view.Centre();
  // centre + t * ray (world = camera axes here) on the plane.
  const double t =
      (10.0 + 0.2 * centre.x() - centre.z()) / (ray.z() - 0.2 * ray.x());
  return t * ray.z();
}

struct Scene {
  std::vector<MvsView> views;
  std::vector<ViewDepth> depths;
  std::vector<std::vector<int>> candidates = {{1}, {0}};
};

// `count` views, view i at x = i, each checked against all the others.
Scene MakeScene(int stride, int count = 2) {
  Scene scene;
  scene.candidates.assign(count, {});
  for (int i = 0; i < count; ++i)
    for (int j = 0; j < count; ++j)
      if (j != i) scene.candidates[i].push_back(j);
  for (int i = 0; i < count; ++i) {
    MvsView view;
    view.camera =
        Camera::FromFocalLength(CameraModelId::kPinhole, kFocal, kSize, kSize);
    view.cam_from_world =
        Rigid3(Eigen::Quaterniond::Identity(), Eigen::Vector3d(-1.0 * i, 0, 0));
    ViewDepth vd;
    vd.stride = stride;
    vd.depth = cv::Mat(kSize / stride, kSize / stride, CV_32F);
    vd.confidence = cv::Mat(vd.depth.size(), CV_32F, cv::Scalar(1));
    for (int r = 0; r < vd.depth.rows; ++r)
      for (int c = 0; c < vd.depth.cols; ++c)
        vd.depth.at<float>(r, c) = static_cast<float>(
            PlaneDepth(view, c * stride + 0.5, r * stride + 0.5));
    scene.views.push_back(view);
    scene.depths.push_back(vd);
  }
  return scene;
}

TEST(CrossViewConsistency, AgreeingDepthsAreAveragedOnASlantedPlane) {
  for (int stride : {1, 2}) {
    Scene scene = MakeScene(stride);
    const int r = 25 / stride, c = 40 / stride;
    const double truth = scene.depths[0].depth.at<float>(r, c);
    const double footprint = truth / kFocal;
    scene.depths[0].depth.at<float>(r, c) += 0.8 * footprint;  // noise
    DaisyMvsOptions options;
    options.cross_view_min_views = 0;  // average only
    options.cross_view_ground_px = 2.0;
    const CrossViewConsistencyStats stats = FilterByCrossViewConsistency(
        scene.views, scene.candidates, options, &scene.depths);
    EXPECT_EQ(stats.removed, 0);
    // The other view's depth of the same point, interpolated between its
    // pixels, is the plane's: the mean halves the error. The nearest pixel
    // alone would be up to half a pixel (0.2 footprints per pixel) off.
    EXPECT_NEAR(scene.depths[0].depth.at<float>(r, c), truth + 0.4 * footprint,
                0.02 * footprint)
        << "stride " << stride;
    // Exact depths stay on the plane (nearest-pixel look-ups would move
    // them by up to 0.05 footprints). Points left of x = 14 fall within a
    // pixel of view 1's border (10 px of disparity), where the nearest pixel
    // is used.
    double worst = 0;
    const cv::Mat& depth = scene.depths[0].depth;
    for (int y = 0; y < depth.rows; ++y)
      for (int x = 14 / stride; x < depth.cols; ++x)
        if (x != c || y != r)
          worst = std::max(worst,
                           std::abs(depth.at<float>(y, x) -
                                    PlaneDepth(scene.views[0], x * stride + 0.5,
                                               y * stride + 0.5)) /
                               footprint);
    EXPECT_LT(worst, 0.01) << "stride " << stride;
  }
}

TEST(CrossViewConsistency, TheMedianIgnoresAnAgreeingDepthNearTheTolerance) {
  Scene scene = MakeScene(1, 3);
  const int r = 30, c = 60;
  const double truth = scene.depths[0].depth.at<float>(r, c);
  const double footprint = truth / kFocal;
  // View 1 is 1.5 ground px behind everywhere: within the 2 px tolerance.
  scene.depths[1].depth *= 1.0 + 1.5 / kFocal;
  DaisyMvsOptions options;
  options.cross_view_ground_px = 2.0;
  FilterByCrossViewConsistency(scene.views, scene.candidates, options,
                               &scene.depths);
  // The median of the truth, truth + 1.5 and the truth (view 2); the mean
  // would be half a ground pixel behind.
  EXPECT_NEAR(scene.depths[0].depth.at<float>(r, c), truth, 0.02 * footprint);
  // And view 1's own depth goes back to the plane, the two others' (to
  // within what the depth ratio misses: its point, 1.5 px behind, projects
  // into the others beside the pixel of its true point on the slant).
  const double in_1 = PlaneDepth(scene.views[1], 50.5, 30.5);
  EXPECT_NEAR(scene.depths[1].depth.at<float>(30, 50), in_1,
              0.05 * in_1 / kFocal);
}

TEST(CrossViewConsistency, ADisagreeingDepthIsRemovedOrKept) {
  Scene scene = MakeScene(1);
  const double truth = scene.depths[0].depth.at<float>(50, 50);
  scene.depths[0].depth.at<float>(50, 50) += 5 * truth / kFocal;  // 5 px
  DaisyMvsOptions options;
  options.cross_view_ground_px = 2.0;
  options.cross_view_min_views = 0;
  Scene kept = scene;
  FilterByCrossViewConsistency(kept.views, kept.candidates, options,
                               &kept.depths);
  EXPECT_FLOAT_EQ(kept.depths[0].depth.at<float>(50, 50),
                  scene.depths[0].depth.at<float>(50, 50));

  options.cross_view_min_views = 1;
  const CrossViewConsistencyStats stats = FilterByCrossViewConsistency(
      scene.views, scene.candidates, options, &scene.depths);
  EXPECT_EQ(scene.depths[0].depth.at<float>(50, 50), 0.0f);
  EXPECT_EQ(scene.depths[0].confidence.at<float>(50, 50), 0.0f);
  // Pixels whose point falls outside the other view also go: only those
  // and the bad one.
  EXPECT_GT(stats.removed, 0);
  EXPECT_LT(stats.removed, stats.tested / 5);

  options.cross_view_min_views = 0;
  options.cross_view_average = false;  // nothing to do
  Scene off = MakeScene(1);
  const cv::Mat before = off.depths[0].depth.clone();
  FilterByCrossViewConsistency(off.views, off.candidates, options, &off.depths);
  EXPECT_EQ(cv::countNonZero(before != off.depths[0].depth), 0);
}

}  // namespace
}  // namespace ento3d
