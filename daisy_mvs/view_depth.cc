#include "daisy_mvs/view_depth.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <vector>

#include <Eigen/Geometry>

#include "core/camera.h"
#include "core/principal_axes.h"

namespace ento3d {

ViewDepth CombinePairDepths(const std::vector<PairDepth>& pairs,
                            double focal_px, const DaisyMvsOptions& options) {
  ViewDepth out;
  out.stride = options.stride;
  if (pairs.empty()) return out;
  const int rows = pairs[0].depth.rows, cols = pairs[0].depth.cols;
  out.depth = cv::Mat::zeros(rows, cols, CV_32F);
  out.confidence = cv::Mat::zeros(rows, cols, CV_32F);
  const int n = static_cast<int>(pairs.size());
  const double tolerance_per_depth = options.consistency_ground_px / focal_px;
  std::vector<float> depths(n), ratios(n);
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      int valid = 0;
      for (int k = 0; k < n; ++k) {
        const float d = pairs[k].depth.at<float>(r, c);
        if (d > 0) {
          depths[valid] = d;
          ratios[valid] = pairs[k].ratio.at<float>(r, c);
          ++valid;
        }
      }
      if (valid < options.min_consistent_pairs) continue;
      int best = -1, best_support = 0;
      for (int k = 0; k < valid; ++k) {
        const double tolerance = tolerance_per_depth * depths[k];
        int support = 0;
        for (int m = 0; m < valid; ++m)
          support += std::abs(depths[m] - depths[k]) <= tolerance;
        if (support > best_support ||
            (support == best_support && ratios[k] > ratios[best])) {
          best_support = support;
          best = k;
        }
      }
      if (best_support < options.min_consistent_pairs) continue;
      const double tolerance = tolerance_per_depth * depths[best];
      double sum = 0;
      for (int m = 0; m < valid; ++m) {
        if (std::abs(depths[m] - depths[best]) <= tolerance) sum += depths[m];
      }
      out.depth.at<float>(r, c) = static_cast<float>(sum / best_support);
      out.confidence.at<float>(r, c) = static_cast<float>(best_support) / n;
    }
  }
  return out;
}

namespace {

// The normal of the plane through the valid back-projected points within
// `radius` samples of (r, c) (least squares: the smallest eigenvector of
// their scatter), or zero when fewer than 3 are there or they lie on a line.
Eigen::Vector3d PlaneFitNormal(
    const cv::Mat& depth, int r, int c, int radius,
    const std::function<Eigen::Vector3d(int, int)>& point) {
  std::vector<Eigen::Vector3d> points;
  for (int y = std::max(0, r - radius);
       y <= std::min(depth.rows - 1, r + radius); ++y)
    for (int x = std::max(0, c - radius);
         x <= std::min(depth.cols - 1, c + radius); ++x)
      if (depth.at<float>(y, x) > 0) points.push_back(point(y, x));
  if (points.size() < 3) return Eigen::Vector3d::Zero();
  const PrincipalAxes pca = ComputePrincipalAxes(points);
  // Collinear points (a one-sample-wide streak) define no plane.
  if (!(pca.eigenvalues(1) > 1e-6 * pca.eigenvalues(2)))
    return Eigen::Vector3d::Zero();
  return pca.axes.col(0);
}

}  // namespace

void ComputeDepthNormals(const Camera& camera, ViewDepth* view_depth) {
  // Window of the fallback fit: wide enough to hold a plane's worth of
  // samples across a leg two or three samples wide.
  constexpr int kFitRadius = 2;
  const cv::Mat& depth = view_depth->depth;
  const int s = view_depth->stride;
  view_depth->normal = cv::Mat::zeros(depth.size(), CV_32FC3);
  auto point = [&](int r, int c) {
    const double d = depth.at<float>(r, c);
    return Eigen::Vector3d(
        camera.RayFromPixel(Eigen::Vector2d(c * s + 0.5, r * s + 0.5)) * d);
  };
  for (int r = 0; r < depth.rows; ++r) {
    for (int c = 0; c < depth.cols; ++c) {
      if (depth.at<float>(r, c) <= 0) continue;
      // Central differences where both sides exist, else one-sided; where a
      // side is missing in both directions (thin parts, ragged edges), a
      // plane through the valid samples around.
      const int c0 = (c > 0 && depth.at<float>(r, c - 1) > 0) ? c - 1 : c;
      const int c1 =
          (c + 1 < depth.cols && depth.at<float>(r, c + 1) > 0) ? c + 1 : c;
      const int r0 = (r > 0 && depth.at<float>(r - 1, c) > 0) ? r - 1 : r;
      const int r1 =
          (r + 1 < depth.rows && depth.at<float>(r + 1, c) > 0) ? r + 1 : r;
      Eigen::Vector3d n = Eigen::Vector3d::Zero();
      if (c0 != c1 && r0 != r1)
        n = (point(r, c1) - point(r, c0)).cross(point(r1, c) - point(r0, c));
      if (n.norm() == 0) n = PlaneFitNormal(depth, r, c, kFitRadius, point);
      if (n.norm() == 0) continue;
      n.normalize();
      if (n.dot(point(r, c)) > 0) n = -n;  // face the camera
      view_depth->normal.at<cv::Vec3f>(r, c) = cv::Vec3f(n.x(), n.y(), n.z());
    }
  }
}

}  // namespace ento3d
