#include "daisy_mvs/depth_consistency.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace ento3d {
namespace {

// The depth map value of view `vd` nearest image position `xy`, or 0.
float LookUpDepth(const ViewDepth& vd, const Eigen::Vector2d& xy) {
  // Map pixel (c, r) is image pixel (c * stride, r * stride), centre +0.5.
  const int c = static_cast<int>(std::lround((xy.x() - 0.5) / vd.stride));
  const int r = static_cast<int>(std::lround((xy.y() - 0.5) / vd.stride));
  if (c < 0 || r < 0 || c >= vd.depth.cols || r >= vd.depth.rows) return 0.0f;
  return vd.depth.at<float>(r, c);
}

// The depth of view `vd` at image position `xy`, interpolated bilinearly
// between the four map pixels around it when all have depths within
// `spread` of each other (one surface), else the nearest pixel's.
float InterpolateDepth(const ViewDepth& vd, const Eigen::Vector2d& xy,
                       double spread) {
  const double u = (xy.x() - 0.5) / vd.stride, v = (xy.y() - 0.5) / vd.stride;
  const int cols = vd.depth.cols, rows = vd.depth.rows;
  // Within half a map pixel of the border the border pixels' values hold.
  if (!(u > -0.5 && v > -0.5 && u < cols - 0.5 && v < rows - 0.5)) return 0.0f;
  if (cols < 2 || rows < 2) return LookUpDepth(vd, xy);
  const int c = std::clamp(static_cast<int>(std::floor(u)), 0, cols - 2);
  const int r = std::clamp(static_cast<int>(std::floor(v)), 0, rows - 2);
  const double fu = std::clamp(u - c, 0.0, 1.0),
               fv = std::clamp(v - r, 0.0, 1.0);
  const float d00 = vd.depth.at<float>(r, c),
              d01 = vd.depth.at<float>(r, c + 1),
              d10 = vd.depth.at<float>(r + 1, c),
              d11 = vd.depth.at<float>(r + 1, c + 1);
  const float lo = std::min(std::min(d00, d01), std::min(d10, d11));
  const float hi = std::max(std::max(d00, d01), std::max(d10, d11));
  if (lo <= 0 || hi - lo > spread) return LookUpDepth(vd, xy);
  return static_cast<float>((1 - fv) * ((1 - fu) * d00 + fu * d01) +
                            fv * ((1 - fu) * d10 + fu * d11));
}

// The median of `values` (the mean of the middle two for an even count),
// which it reorders: robust to an agreeing depth near the tolerance.
double Median(std::vector<double>* values) {
  std::vector<double>& v = *values;
  const size_t half = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + half, v.end());
  if (v.size() % 2 == 1) return v[half];
  const double upper = v[half];
  return 0.5 * (upper + *std::max_element(v.begin(), v.begin() + half));
}

}  // namespace

CrossViewConsistencyStats FilterByCrossViewConsistency(
    const std::vector<MvsView>& views,
    const std::vector<std::vector<int>>& candidates,
    const DaisyMvsOptions& options, std::vector<ViewDepth>* depths) {
  CrossViewConsistencyStats stats;
  if (options.cross_view_min_views <= 0 && !options.cross_view_average)
    return stats;
  const std::vector<ViewDepth>& input = *depths;
  std::vector<cv::Mat> filtered(views.size()),
      filtered_confidence(views.size());
  long tested = 0, removed = 0;
#pragma omp parallel for schedule(dynamic) reduction(+ : tested, removed)
  for (int i = 0; i < static_cast<int>(views.size()); ++i) {
    const ViewDepth& vd = input[i];
    if (vd.depth.empty()) continue;
    const MvsView& view = views[i];
    const Rigid3 world_from_cam = view.cam_from_world.Inverse();
    cv::Mat out = vd.depth.clone();
    cv::Mat confidence = vd.confidence.clone();
    std::vector<double> agreeing;
    for (int r = 0; r < vd.depth.rows; ++r) {
      for (int c = 0; c < vd.depth.cols; ++c) {
        const float d = vd.depth.at<float>(r, c);
        if (d <= 0) continue;
        ++tested;
        const Eigen::Vector3d world =
            world_from_cam * (view.camera.RayFromPixel(Eigen::Vector2d(
                                  c * vd.stride + 0.5, r * vd.stride + 0.5)) *
                              d);
        // This view's depth and the agreeing ones, as depths of this view.
        agreeing.assign(1, d);
        for (int j : candidates[i]) {
          const ViewDepth& other = input[j];
          if (other.depth.empty()) continue;
          const Eigen::Vector3d in_j = views[j].cam_from_world * world;
          Eigen::Vector2d xy;
          if (!views[j].camera.Project(in_j, &xy)) continue;
          const double tolerance = options.cross_view_ground_px /
                                   views[j].camera.MeanFocalLength() * in_j.z();
          const float dj = InterpolateDepth(other, xy, tolerance);
          if (dj <= 0) continue;
          if (std::abs(dj - in_j.z()) > tolerance) continue;
          // The other view's point, expressed as a depth of this view: its
          // ray through this pixel, scaled by the depth ratio.
          agreeing.push_back(d * (dj / in_j.z()));
        }
        const int agree = static_cast<int>(agreeing.size()) - 1;
        if (agree < options.cross_view_min_views) {
          out.at<float>(r, c) = 0.0f;
          confidence.at<float>(r, c) = 0.0f;
          ++removed;
        } else if (options.cross_view_average) {
          out.at<float>(r, c) = static_cast<float>(Median(&agreeing));
        }
      }
    }
    filtered[i] = out;
    filtered_confidence[i] = confidence;
  }
  for (size_t i = 0; i < views.size(); ++i) {
    if (filtered[i].empty()) continue;
    (*depths)[i].depth = filtered[i];
    (*depths)[i].confidence = filtered_confidence[i];
  }
  stats.tested = tested;
  stats.removed = removed;
  return stats;
}

}  // namespace ento3d
