// What multi-view stereo needs of one view: its camera, pose and pixels.
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/camera.h"
#include "core/rigid3.h"
#include "core/types.h"

namespace ento3d {

struct MvsView {
  image_t image_id = kInvalidImageId;
  std::string name;  // file stem for outputs ("t0_p00")
  // The image's file name as in a COLMAP model ("t0_p00.png"), naming the
  // COLMAP-format maps; empty = name + ".png".
  std::string image_name;
  Camera camera;  // distortion-free models match fastest
  Rigid3 cam_from_world;
  cv::Mat gray;   // CV_8UC1
  cv::Mat color;  // CV_8UC3 (BGR) for point colours, or empty
  cv::Mat mask;   // CV_8UC1 (non-zero = specimen), or empty = all

  Eigen::Vector3d Centre() const { return cam_from_world.Centre(); }
  std::string ImageName() const {
    return image_name.empty() ? name + ".png" : image_name;
  }
};

// The scene's bounding sphere: the depth range of every ray.
struct BoundingSphere {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  double radius = 0.0;
};

// A sphere around the point the views look at (least-squares closest point
// to all optical axes), with a radius of `fraction` of the mean distance of
// the cameras to it. Used when neither options nor sparse points give one.
BoundingSphere SphereFromCameras(const std::vector<MvsView>& views,
                                 double fraction);

// A sphere holding the given points: centre at their median, radius the
// `percentile` distance times `margin`.
BoundingSphere SphereFromPoints(const std::vector<Eigen::Vector3d>& points,
                                double percentile, double margin);

// Neighbours of view `reference`: up to `count` views whose triangulation
// angle at the sphere centre lies within [min_deg, max_deg], preferring
// angles near `ideal_deg` and baselines in different directions in the
// reference image (so that pan neighbours and the views above and below are
// both used on a turntable rig). Indices into `views`, best first.
std::vector<int> SelectNeighbours(const std::vector<MvsView>& views,
                                  int reference, const BoundingSphere& sphere,
                                  int count, double min_deg, double max_deg,
                                  double ideal_deg = 15.0);

}  // namespace ento3d
