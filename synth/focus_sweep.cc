#include "synth/focus_sweep.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <opencv2/imgproc.hpp>

#include "core/error.h"

namespace ento3d {

double FocusSweep::WorstDefocusMm() const {
  const double first = PlaneDepthAtSliceZero(0);
  const double last = PlaneDepthAtSliceZero(slices - 1);
  const double inside = slices > 1 ? 0.5 * rail_step_mm : 0.0;
  return std::max({first - near_depth_mm, far_depth_mm - last, inside});
}

FocusSweep PlanFocusSweep(const RigModel& rig,
                          const std::vector<Eigen::Vector3f>& points,
                          int slices, double rail_step_mm) {
  Require<OptionError>(rail_step_mm > 0, "rail_step_mm = ", rail_step_mm,
                       ": must be positive");
  Require<OptionError>(!points.empty(), "focus sweep: the specimen is empty");
  Require<OptionError>(slices >= 0 && slices <= 100, "slices = ", slices,
                       ": must lie in [0, 100] (0: from the depth range)");
  FocusSweep sweep;
  sweep.rail_step_mm = rail_step_mm;
  sweep.near_depth_mm = std::numeric_limits<double>::max();
  sweep.far_depth_mm = std::numeric_limits<double>::lowest();
  for (const RigView& view : rig.views()) {
    const Rigid3 cam_from_world = rig.CamFromWorld(view, 0.0);
    for (const Eigen::Vector3f& p : points) {
      const double z = (cam_from_world * p.cast<double>()).z();
      sweep.near_depth_mm = std::min(sweep.near_depth_mm, z);
      sweep.far_depth_mm = std::max(sweep.far_depth_mm, z);
    }
  }
  const double span = sweep.far_depth_mm - sweep.near_depth_mm;
  // N planes a step apart leave every depth within half a step of one when
  // (N - 1) steps + one step cover the span.
  sweep.slices = slices > 0 ? slices
                            : std::max(1, static_cast<int>(std::ceil(
                                              span / rail_step_mm - 1e-9)));
  sweep.focus_distance_mm = 0.5 * (sweep.near_depth_mm + sweep.far_depth_mm) -
                            0.5 * (sweep.slices - 1) * rail_step_mm;
  const double distance = rig.config().geometry.distance_mm;
  Require<OptionError>(
      (sweep.slices - 1) * rail_step_mm < 0.5 * distance, sweep.slices,
      " slices of ", rail_step_mm,
      " mm would move the camera more than half way to the specimen "
      "(distance ",
      distance, " mm); use fewer slices or a shorter rail step");
  Require<OptionError>(
      sweep.focus_distance_mm > 0, "focus sweep: ", sweep.slices, " slices of ",
      rail_step_mm, " mm put the focal plane behind the camera");
  return sweep;
}

cv::Mat OracleFocusFusion(const std::vector<cv::Mat>& slices,
                          const std::vector<Rigid3>& slice_cam_from_world,
                          const Rigid3& reference_cam_from_world,
                          const cv::Mat& reference_depth_mm,
                          const Camera& camera, double focus_distance_mm) {
  Require<OptionError>(
      !slices.empty() && slices.size() == slice_cam_from_world.size(),
      "oracle fusion: needs one pose per slice");
  Require<OptionError>(reference_depth_mm.type() == CV_32F &&
                           reference_depth_mm.size() == slices[0].size(),
                       "oracle fusion: needs a CV_32F depth map of the "
                       "slices' size");
  for (const cv::Mat& s : slices) {
    Require<OptionError>(
        s.size() == slices[0].size() && s.type() == slices[0].type(),
        "oracle fusion: slices differ in size or type");
  }
  const int n = static_cast<int>(slices.size());
  const cv::Size size = slices[0].size();
  const Rigid3 world_from_ref = reference_cam_from_world.Inverse();
  // Per pixel: the chosen slice and where the point lies in it (OpenCV's
  // pixel centres are integers, ours are at +0.5).
  cv::Mat choice(size, CV_32S, cv::Scalar(-1));
  std::vector<cv::Mat> map_x(n), map_y(n);
  for (int s = 0; s < n; ++s) {
    map_x[s] = cv::Mat(size, CV_32F, cv::Scalar(-10));
    map_y[s] = cv::Mat(size, CV_32F, cv::Scalar(-10));
  }
  for (int y = 0; y < size.height; ++y) {
    for (int x = 0; x < size.width; ++x) {
      const float z = reference_depth_mm.at<float>(y, x);
      if (!(z > 0)) continue;
      const Eigen::Vector3d world =
          world_from_ref * (z * camera.RayFromPixel({x + 0.5, y + 0.5}));
      int best = -1;
      double best_defocus = std::numeric_limits<double>::max();
      Eigen::Vector3d best_in_cam;
      for (int s = 0; s < n; ++s) {
        const Eigen::Vector3d in_cam = slice_cam_from_world[s] * world;
        const double defocus = std::abs(in_cam.z() - focus_distance_mm);
        if (defocus < best_defocus) {
          best_defocus = defocus;
          best = s;
          best_in_cam = in_cam;
        }
      }
      Eigen::Vector2d xy;
      if (!camera.Project(best_in_cam, &xy)) continue;
      choice.at<int>(y, x) = best;
      map_x[best].at<float>(y, x) = static_cast<float>(xy.x() - 0.5);
      map_y[best].at<float>(y, x) = static_cast<float>(xy.y() - 0.5);
    }
  }
  cv::Mat fused = slices[0].clone();
  for (int s = 0; s < n; ++s) {
    const cv::Mat chosen = choice == s;
    if (cv::countNonZero(chosen) == 0) continue;
    cv::Mat warped;
    cv::remap(slices[s], warped, map_x[s], map_y[s], cv::INTER_CUBIC,
              cv::BORDER_REPLICATE);
    warped.copyTo(fused, chosen);
  }
  return fused;
}

}  // namespace ento3d
