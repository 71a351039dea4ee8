#include "bench/mesh_raster.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Geometry>
#include <opencv2/imgproc.hpp>

namespace ento3d::bench {

cv::Mat RenderLambert(const TriangleMesh& mesh, const RasterCamera& camera) {
  const int n = camera.size_px;
  const double az = camera.azimuth_deg * M_PI / 180.0;
  const double el = camera.elevation_deg * M_PI / 180.0;
  // Toward the viewer; image right and up.
  const Eigen::Vector3f back(std::cos(el) * std::cos(az),
                             std::cos(el) * std::sin(az), std::sin(el));
  const Eigen::Vector3f right =
      Eigen::Vector3f::UnitZ().cross(back).normalized();
  const Eigen::Vector3f up = back.cross(right);
  const Eigen::Vector3f key = (back + 0.6f * up + 0.3f * right).normalized();
  const float scale = 0.5f * n / camera.radius_mm;

  std::vector<Eigen::Vector3f> screen(mesh.vertices.size());
  for (size_t i = 0; i < mesh.vertices.size(); ++i) {
    const Eigen::Vector3f d = mesh.vertices[i] - camera.centre;
    screen[i] = {0.5f * n + scale * d.dot(right), 0.5f * n - scale * d.dot(up),
                 d.dot(back)};  // larger: nearer
  }
  cv::Mat image(n, n, CV_8UC3, cv::Scalar(255, 255, 255));
  cv::Mat depth(n, n, CV_32F,
                cv::Scalar(-std::numeric_limits<float>::infinity()));
  for (const Eigen::Vector3i& f : mesh.faces) {
    const Eigen::Vector3f& a = screen[f[0]];
    const Eigen::Vector3f& b = screen[f[1]];
    const Eigen::Vector3f& c = screen[f[2]];
    const float area =
        (b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x());
    if (std::abs(area) < 1e-12f) continue;
    Eigen::Vector3f normal =
        (mesh.vertices[f[1]] - mesh.vertices[f[0]])
            .cross(mesh.vertices[f[2]] - mesh.vertices[f[0]])
            .normalized();
    const bool facing = normal.dot(back) >= 0.0f;
    if (!facing) normal = -normal;
    const float shade =
        std::clamp(0.18f + 0.62f * std::max(0.0f, normal.dot(key)) +
                       0.2f * std::max(0.0f, normal.dot(back)),
                   0.0f, 1.0f);
    // Back faces (the inside of an open mesh) in a reddish tint.
    const cv::Vec3b colour =
        facing ? cv::Vec3b(uint8_t(235 * shade), uint8_t(225 * shade),
                           uint8_t(215 * shade))
               : cv::Vec3b(uint8_t(120 * shade), uint8_t(120 * shade),
                           uint8_t(230 * shade));
    const int x0 =
        std::max(0, int(std::floor(std::min({a.x(), b.x(), c.x()}))));
    const int x1 =
        std::min(n - 1, int(std::ceil(std::max({a.x(), b.x(), c.x()}))));
    const int y0 =
        std::max(0, int(std::floor(std::min({a.y(), b.y(), c.y()}))));
    const int y1 =
        std::min(n - 1, int(std::ceil(std::max({a.y(), b.y(), c.y()}))));
    for (int y = y0; y <= y1; ++y) {
      for (int x = x0; x <= x1; ++x) {
        const float px = x + 0.5f, py = y + 0.5f;
        const float w0 =
            ((b.x() - px) * (c.y() - py) - (b.y() - py) * (c.x() - px)) / area;
        const float w1 =
            ((c.x() - px) * (a.y() - py) - (c.y() - py) * (a.x() - px)) / area;
        const float w2 = 1.0f - w0 - w1;
        if (w0 < 0 || w1 < 0 || w2 < 0) continue;
        // Back faces lose depth ties, so a two-sided sheet (a closed wing,
        // both sides at one position) shows its front.
        const float z_face = w0 * a.z() + w1 * b.z() + w2 * c.z();
        const float z =
            facing ? z_face : z_face - 1e-5f * std::max(1.0f, std::abs(z_face));
        float& best = depth.at<float>(y, x);
        if (z <= best) continue;
        best = z;
        image.at<cv::Vec3b>(y, x) = colour;
      }
    }
  }
  return image;
}

cv::Mat RenderComparison(const std::vector<std::string>& titles,
                         const std::vector<const TriangleMesh*>& meshes,
                         RasterCamera camera,
                         const std::vector<Eigen::Vector2d>& views) {
  const int n = camera.size_px;
  const int title_px = 28;
  cv::Mat sheet(title_px + n * int(views.size()), n * int(meshes.size()),
                CV_8UC3, cv::Scalar(255, 255, 255));
  for (size_t m = 0; m < meshes.size(); ++m) {
    cv::putText(sheet, titles[m], {int(m) * n + 8, 20},
                cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(0, 0, 0), 1,
                cv::LINE_AA);
    for (size_t v = 0; v < views.size(); ++v) {
      camera.azimuth_deg = views[v].x();
      camera.elevation_deg = views[v].y();
      RenderLambert(*meshes[m], camera)
          .copyTo(sheet(cv::Rect(int(m) * n, title_px + int(v) * n, n, n)));
    }
    cv::line(sheet, {int(m) * n, 0}, {int(m) * n, sheet.rows},
             cv::Scalar(200, 200, 200));
  }
  return sheet;
}

}  // namespace ento3d::bench
