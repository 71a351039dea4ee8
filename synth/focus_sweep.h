// The focus sweep of a synthetic rig: how many slices a view needs and where
// the lens is focused, so that every surface point of the specimen lies
// within half a rail step of some slice's focal plane in every view, and an
// "oracle" fusion that checks it (the best slice per pixel, chosen from the
// true depth).
//
// The rig shoots every view at one rail position before stepping the rail
// (acquisition.json), so all views share the slice count and the rail
// positions: the sweep covers the union of the views' depth ranges.
#pragma once

#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "core/camera.h"
#include "core/rig_model.h"
#include "core/rigid3.h"

namespace ento3d {

struct FocusSweep {
  int slices = 1;
  double rail_step_mm = 1.0;
  // Camera centre to the plane in focus, along the axis (fixed relative to
  // the camera: the rail moves camera and lens together).
  double focus_distance_mm = 0.0;
  // Nearest and farthest specimen depth over all views, seen from the
  // camera at the reference slice 0.
  double near_depth_mm = 0.0;
  double far_depth_mm = 0.0;

  // Depth of slice s's focal plane seen from the camera at slice 0 (the
  // rail moves the camera toward the specimen).
  double PlaneDepthAtSliceZero(int s) const {
    return focus_distance_mm + s * rail_step_mm;
  }
  // Largest distance of a specimen depth to its nearest focal plane.
  double WorstDefocusMm() const;
};

// Plans the sweep for the rig's views (at slice 0) and the specimen's
// surface points (world mm). `slices` > 0 fixes the count and centres the
// sweep on the depth range; 0 takes the fewest slices that leave no point
// farther than half a step from a focal plane. Throws OptionError when
// rail_step_mm <= 0, points is empty, or the slices would move the camera
// more than half way to the specimen.
FocusSweep PlanFocusSweep(const RigModel& rig,
                          const std::vector<Eigen::Vector3f>& points,
                          int slices, double rail_step_mm);

// Best slice per pixel from the true depth: every specimen pixel of the
// reference view (depth > 0) is taken from the slice whose focal plane is
// nearest to it, resampled (bicubic) where the point appears in that slice;
// background pixels come from the first slice. `slices` are the rendered slices
// (any type OpenCV remaps, all one size), `slice_cam_from_world[s]` their
// poses, `reference_cam_from_world` the pose the depth map was rendered
// at (slice 0's for the rig's reference). Returns an image like the slices.
// Throws OptionError for mismatched inputs.
cv::Mat OracleFocusFusion(const std::vector<cv::Mat>& slices,
                          const std::vector<Rigid3>& slice_cam_from_world,
                          const Rigid3& reference_cam_from_world,
                          const cv::Mat& reference_depth_mm,
                          const Camera& camera, double focus_distance_mm);

}  // namespace ento3d
