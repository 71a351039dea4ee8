#include "sfm/model_picture.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "core/principal_axes.h"

namespace ento3d {
namespace {

constexpr int kHeaderPx = 28;
constexpr int kGapPx = 4;
const cv::Scalar kBackground(40, 40, 40);
const cv::Scalar kCamera(40, 40, 255);

double Quantile(std::vector<double> values, double q) {
  const size_t i = static_cast<size_t>(q * (values.size() - 1));
  std::nth_element(values.begin(), values.begin() + i, values.end());
  return values[i];
}

// One panel: screen x along `right`, screen y along -`up`, points drawn
// from the farthest along `toward_viewer` to the nearest.
struct PanelAxes {
  Eigen::Vector3d right, up, toward_viewer;
};

}  // namespace

bool ModelPictureOptions::Check(std::string* error) const {
  if (panel_px < 64 || panel_px > 8192 ||
      !(frame_quantile >= 0 && frame_quantile < 0.5) || point_radius_px < 0 ||
      point_radius_px > 20 ||
      !(camera_line_fraction >= 0 && camera_line_fraction <= 0.5)) {
    *error = StrCat("model picture: panel ", panel_px, " px, quantile ",
                    frame_quantile, ", point radius ", point_radius_px,
                    ", camera line ", camera_line_fraction,
                    ": use 64..8192 px, a quantile in [0, 0.5), a radius of "
                    "0..20 px and a line fraction in [0, 0.5]");
    return false;
  }
  return true;
}

cv::Mat RenderModelPicture(const Reconstruction& model,
                           const std::string& title,
                           const ModelPictureOptions& options) {
  std::string error;
  Require<OptionError>(options.Check(&error), error);
  Require(!model.images().empty() && !model.points3D().empty(),
          "model picture: the model has ", model.images().size(),
          " images and ", model.points3D().size(), " points; nothing to draw");
  // Per camera: centre, viewing direction and its image's up (-y).
  std::vector<Eigen::Vector3d> points, centres, directions, image_ups;
  std::vector<cv::Scalar> colours;
  for (const auto& [id, p] : model.points3D()) {
    points.push_back(p.xyz);
    colours.emplace_back(p.color[2], p.color[1], p.color[0]);
  }
  for (const auto& [id, image] : model.images()) {
    centres.push_back(image.ProjectionCentre());
    directions.push_back(image.ViewingDirection());
    image_ups.push_back(-(image.cam_from_world.rotation.conjugate() *
                          Eigen::Vector3d::UnitY()));
  }

  // Up: the normal of the cameras' plane when they span one, else of the
  // points'.
  const PrincipalAxes point_axes = ComputePrincipalAxes(points);
  PrincipalAxes axes = point_axes;
  if (centres.size() >= 3) {
    const PrincipalAxes camera_axes = ComputePrincipalAxes(centres);
    if (camera_axes.eigenvalues[1] > 1e-2 * camera_axes.eigenvalues[2]) {
      axes = camera_axes;
    }
  }
  // Pointing up: cameras are mostly held upright, so their image up (-y)
  // tells; where it does not (a drone looking straight down), the side the
  // cameras look from.
  Eigen::Vector3d up = axes.axes.col(0);
  double upright = 0, facing = 0;
  for (size_t i = 0; i < centres.size(); ++i) {
    upright += image_ups[i].dot(up);
    facing +=
        (centres[i] - point_axes.centroid).dot(up) - directions[i].dot(up);
  }
  const bool held_upright = std::abs(upright) > 0.3 * centres.size();
  if ((held_upright ? upright : facing) < 0) up = -up;
  const Eigen::Vector3d long_axis = axes.axes.col(2);
  const Eigen::Vector3d across = up.cross(long_axis);
  const PanelAxes top{long_axis, -across, up};
  const PanelAxes side{long_axis, up, -across};

  // One scale for both panels, from the framed extent along each axis.
  auto extent = [&](const Eigen::Vector3d& axis, double* lo, double* hi) {
    std::vector<double> along;
    along.reserve(points.size());
    for (const Eigen::Vector3d& p : points) along.push_back(p.dot(axis));
    *lo = Quantile(along, options.frame_quantile);
    *hi = Quantile(along, 1 - options.frame_quantile);
    for (const Eigen::Vector3d& c : centres) {
      *lo = std::min(*lo, c.dot(axis));
      *hi = std::max(*hi, c.dot(axis));
    }
  };
  double lo[3], hi[3];
  extent(long_axis, &lo[0], &hi[0]);
  extent(across, &lo[1], &hi[1]);
  extent(up, &lo[2], &hi[2]);
  const double span =
      std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2], 1e-12});
  const double margin = 0.06 * options.panel_px;
  const double scale = (options.panel_px - 2 * margin) / span;

  const int size = options.panel_px;
  cv::Mat picture(kHeaderPx + size, 2 * size + kGapPx, CV_8UC3, kBackground);
  picture.colRange(size, size + kGapPx).setTo(cv::Scalar(90, 90, 90));
  auto draw_panel = [&](const PanelAxes& view, int x0, const char* label) {
    cv::Mat panel = picture(cv::Rect(x0, kHeaderPx, size, size));
    // The framed box's centre along a screen axis (a combination of the
    // three framing axes).
    auto centre_of = [&](const Eigen::Vector3d& axis) {
      const double a = axis.dot(long_axis), b = axis.dot(across),
                   c = axis.dot(up);
      return 0.5 *
             (a * (lo[0] + hi[0]) + b * (lo[1] + hi[1]) + c * (lo[2] + hi[2]));
    };
    const double mid_x = centre_of(view.right), mid_y = centre_of(view.up);
    auto pixel = [&](const Eigen::Vector3d& p) {
      return cv::Point2d(0.5 * size + scale * (p.dot(view.right) - mid_x),
                         0.5 * size - scale * (p.dot(view.up) - mid_y));
    };
    std::vector<size_t> order(points.size());
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](size_t a, size_t b) {
      return points[a].dot(view.toward_viewer) <
             points[b].dot(view.toward_viewer);
    });
    for (size_t i : order) {
      const cv::Point2d q = pixel(points[i]);
      if (q.x < 0 || q.y < 0 || q.x >= size || q.y >= size) continue;
      if (options.point_radius_px == 0) {
        panel.at<cv::Vec3b>(cvFloor(q.y), cvFloor(q.x)) =
            cv::Vec3b(colours[i][0], colours[i][1], colours[i][2]);
      } else {
        cv::circle(panel, q, options.point_radius_px, colours[i], cv::FILLED);
      }
    }
    const double line = options.camera_line_fraction * size;
    for (size_t i = 0; i < centres.size(); ++i) {
      const cv::Point2d c = pixel(centres[i]);
      const Eigen::Vector3d d = directions[i];
      const cv::Point2d along(d.dot(view.right), -d.dot(view.up));
      cv::line(panel, c, c + line * along, kCamera, 1, cv::LINE_AA);
      cv::circle(panel, c, 3, kCamera, cv::FILLED, cv::LINE_AA);
    }
    cv::putText(panel, label, cv::Point(8, size - 10), cv::FONT_HERSHEY_SIMPLEX,
                0.5, cv::Scalar(220, 220, 220), 1, cv::LINE_AA);
  };
  draw_panel(top, 0, "top");
  draw_panel(side, size + kGapPx, "side");
  const std::string header =
      StrCat(title, ": ", model.images().size(), " cameras (red), ",
             model.points3D().size(), " points");
  cv::putText(picture, header, cv::Point(8, 19), cv::FONT_HERSHEY_SIMPLEX, 0.55,
              cv::Scalar(235, 235, 235), 1, cv::LINE_AA);
  return picture;
}

}  // namespace ento3d
