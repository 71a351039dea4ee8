#include "sfm/model_picture.h"

#include <cmath>

#include <gtest/gtest.h>

#include "core/camera.h"
#include "core/error.h"

namespace ento3d {
namespace {

// 12 cameras on a horizontal ring of radius 10 around a green cluster of
// points at the origin, all looking at it (a turntable sequence).
Reconstruction RingModel() {
  Reconstruction model;
  Camera camera =
      Camera::FromFocalLength(CameraModelId::kSimpleRadial, 500, 640, 480);
  camera.camera_id = 1;
  model.AddCamera(camera);
  for (int i = 0; i < 12; ++i) {
    const double a = 2 * M_PI * i / 12;
    const Eigen::Vector3d centre(10 * std::cos(a), 10 * std::sin(a), 0);
    const Eigen::Vector3d z = -centre.normalized();
    const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ()).normalized();
    Eigen::Matrix3d r;
    r.row(0) = x.transpose();
    r.row(1) = z.cross(x).transpose();
    r.row(2) = z.transpose();
    Image image;
    image.image_id = i + 1;
    image.camera_id = 1;
    image.name = "view" + std::to_string(i) + ".png";
    image.cam_from_world = Rigid3(Eigen::Quaterniond(r), -r * centre);
    model.AddImage(image);
  }
  for (int i = 0; i < 500; ++i) {
    Point3D p;
    // Above the cameras' height, as a building seen from the street.
    p.xyz = Eigen::Vector3d(std::sin(i * 1.1), std::cos(i * 0.7),
                            1.5 + std::sin(i * 0.3));
    p.color = Vector3ub(0, 255, 0);
    model.AddPoint3D(i + 1, p);
  }
  return model;
}

struct Spread {
  int count = 0;
  double mean_x = 0, mean_y = 0, sd_y = 0;
};

// Where the pixels of one colour lie in a panel.
Spread PixelsOf(const cv::Mat& panel, const cv::Vec3b& colour) {
  Spread s;
  double sy2 = 0;
  for (int y = 0; y < panel.rows; ++y) {
    for (int x = 0; x < panel.cols; ++x) {
      if (panel.at<cv::Vec3b>(y, x) != colour) continue;
      ++s.count;
      s.mean_x += x;
      s.mean_y += y;
      sy2 += static_cast<double>(y) * y;
    }
  }
  if (s.count == 0) return s;
  s.mean_x /= s.count;
  s.mean_y /= s.count;
  s.sd_y = std::sqrt(std::max(0.0, sy2 / s.count - s.mean_y * s.mean_y));
  return s;
}

TEST(ModelPicture, ShowsARingFromAboveAndEdgeOnFromTheSide) {
  ModelPictureOptions options;
  options.panel_px = 300;
  const cv::Mat picture = RenderModelPicture(RingModel(), "ring", options);
  ASSERT_EQ(picture.type(), CV_8UC3);
  ASSERT_EQ(picture.cols, 2 * 300 + 4);
  const int header = picture.rows - 300;
  const cv::Mat top = picture(cv::Rect(0, header, 300, 300));
  const cv::Mat side = picture(cv::Rect(304, header, 300, 300));
  const cv::Vec3b red(40, 40, 255), green(0, 255, 0);
  const Spread top_cameras = PixelsOf(top, red),
               side_cameras = PixelsOf(side, red),
               top_points = PixelsOf(top, green),
               side_points = PixelsOf(side, green);
  ASSERT_GT(top_cameras.count, 12 * 10);
  ASSERT_GT(top_points.count, 100);
  // From above the cameras surround the points...
  EXPECT_NEAR(top_cameras.mean_x, 150, 10);
  EXPECT_NEAR(top_cameras.mean_y, 150, 10);
  EXPECT_NEAR(top_points.mean_x, 150, 10);
  EXPECT_GT(top_cameras.sd_y, 60);
  // ...and from the side they line up at one height, below the points
  // (the cameras' images are upright: up is up).
  EXPECT_LT(side_cameras.sd_y, 5);
  EXPECT_LT(side_points.mean_y, side_cameras.mean_y - 10);
}

TEST(ModelPicture, RejectsAnEmptyModelAndBadOptions) {
  EXPECT_THROW(RenderModelPicture(Reconstruction(), "empty"), Error);
  ModelPictureOptions options;
  options.panel_px = 10;
  EXPECT_THROW(RenderModelPicture(RingModel(), "ring", options), OptionError);
}

}  // namespace
}  // namespace ento3d
