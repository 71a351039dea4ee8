#include "daisy_mvs/view_depth.h"

#include <cmath>

#include <Eigen/Geometry>

#include "core/camera.h"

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

void ComputeDepthNormals(const Camera& camera, ViewDepth* view_depth) {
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
      // Central differences where both sides exist, else one-sided.
      const int c0 = (c > 0 && depth.at<float>(r, c - 1) > 0) ? c - 1 : c;
      const int c1 =
          (c + 1 < depth.cols && depth.at<float>(r, c + 1) > 0) ? c + 1 : c;
      const int r0 = (r > 0 && depth.at<float>(r - 1, c) > 0) ? r - 1 : r;
      const int r1 =
          (r + 1 < depth.rows && depth.at<float>(r + 1, c) > 0) ? r + 1 : r;
      if (c0 == c1 || r0 == r1) continue;
      Eigen::Vector3d n =
          (point(r, c1) - point(r, c0)).cross(point(r1, c) - point(r0, c));
      if (n.norm() == 0) continue;
      n.normalize();
      if (n.dot(point(r, c)) > 0) n = -n;  // face the camera
      view_depth->normal.at<cv::Vec3f>(r, c) = cv::Vec3f(n.x(), n.y(), n.z());
    }
  }
}

}  // namespace ento3d
