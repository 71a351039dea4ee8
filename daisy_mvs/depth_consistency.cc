#include "daisy_mvs/depth_consistency.h"

#include <cmath>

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

}  // namespace

CrossViewConsistencyStats FilterByCrossViewConsistency(
    const std::vector<MvsView>& views,
    const std::vector<std::vector<int>>& candidates,
    const DaisyMvsOptions& options, std::vector<ViewDepth>* depths) {
  CrossViewConsistencyStats stats;
  if (options.cross_view_min_views <= 0) return stats;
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
    for (int r = 0; r < vd.depth.rows; ++r) {
      for (int c = 0; c < vd.depth.cols; ++c) {
        const float d = vd.depth.at<float>(r, c);
        if (d <= 0) continue;
        ++tested;
        const Eigen::Vector3d world =
            world_from_cam * (view.camera.RayFromPixel(Eigen::Vector2d(
                                  c * vd.stride + 0.5, r * vd.stride + 0.5)) *
                              d);
        int agree = 0;
        double sum = d;
        for (int j : candidates[i]) {
          const ViewDepth& other = input[j];
          if (other.depth.empty()) continue;
          const Eigen::Vector3d in_j = views[j].cam_from_world * world;
          Eigen::Vector2d xy;
          if (!views[j].camera.Project(in_j, &xy)) continue;
          const float dj = LookUpDepth(other, xy);
          if (dj <= 0) continue;
          const double tolerance = options.cross_view_ground_px /
                                   views[j].camera.MeanFocalLength() * in_j.z();
          if (std::abs(dj - in_j.z()) > tolerance) continue;
          ++agree;
          // The other view's point, expressed as a depth of this view: its
          // ray through this pixel, scaled by the depth ratio.
          sum += d * (dj / in_j.z());
        }
        if (agree < options.cross_view_min_views) {
          out.at<float>(r, c) = 0.0f;
          confidence.at<float>(r, c) = 0.0f;
          ++removed;
        } else if (options.cross_view_average) {
          out.at<float>(r, c) = static_cast<float>(sum / (agree + 1));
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
