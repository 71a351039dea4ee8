#include "daisy_mvs/thin_part_depth.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

namespace ento3d {

cv::Mat TubeOffsetsPx(const MvsView& view, double max_half_width_px,
                      const ViewDepth& view_depth) {
  const cv::Mat& depth = view_depth.depth;
  if (max_half_width_px <= 0 || view.mask.empty() || depth.empty())
    return cv::Mat();
  // Distance of each specimen pixel's centre to the nearest background
  // pixel's centre: its distance to the silhouette plus half a pixel.
  cv::Mat edge_distance;
  cv::distanceTransform(view.mask != 0, edge_distance, cv::DIST_L2,
                        cv::DIST_MASK_PRECISE);
  // The part's half-width near a pixel: the largest distance within reach
  // (its centre line, at most the widest thin part's half-width away). Next
  // to a wider part (a leg's joint with the body) this is the wider part's,
  // and the pixel is left alone.
  const int reach = static_cast<int>(std::ceil(max_half_width_px + 1.0));
  cv::Mat centre_distance;
  cv::dilate(edge_distance, centre_distance,
             cv::getStructuringElement(cv::MORPH_ELLIPSE,
                                       cv::Size(2 * reach + 1, 2 * reach + 1)));
  const int stride = view_depth.stride;
  cv::Mat offsets(depth.size(), CV_32F, cv::Scalar(-1.0f));
#pragma omp parallel for schedule(static)
  for (int r = 0; r < depth.rows; ++r) {
    for (int c = 0; c < depth.cols; ++c) {
      if (depth.at<float>(r, c) <= 0) continue;
      const int x = c * stride, y = r * stride;
      if (x >= edge_distance.cols || y >= edge_distance.rows ||
          edge_distance.at<float>(y, x) <= 0)  // outside the mask: as matched
        continue;
      const double half_width = centre_distance.at<float>(y, x) - 0.5;
      if (half_width > max_half_width_px || half_width <= 0) continue;
      const double from_centre =
          std::max(0.0, half_width - (edge_distance.at<float>(y, x) - 0.5));
      offsets.at<float>(r, c) = static_cast<float>(std::sqrt(
          std::max(0.0, half_width * half_width - from_centre * from_centre)));
    }
  }
  return offsets;
}

cv::Mat ThinPartSamples(const cv::Mat& tube_offsets_px) {
  if (tube_offsets_px.empty()) return cv::Mat();
  return tube_offsets_px >= 0.0f;
}

ThinPartStats MoveThinPartDepthsToTheSurface(const MvsView& view,
                                             const cv::Mat& tube_offsets_px,
                                             ViewDepth* view_depth) {
  ThinPartStats stats;
  const cv::Mat& offsets = tube_offsets_px;
  if (offsets.empty()) return stats;
  cv::Mat& depth = view_depth->depth;
  const double inv_focal = 1.0 / view.camera.MeanFocalLength();
  for (int r = 0; r < depth.rows; ++r) {
    for (int c = 0; c < depth.cols; ++c) {
      const float in_front_px = offsets.at<float>(r, c);
      if (in_front_px < 0) continue;
      float& d = depth.at<float>(r, c);
      d = static_cast<float>(d * (1.0 - in_front_px * inv_focal));
      ++stats.corrected;
    }
  }
  return stats;
}

}  // namespace ento3d
