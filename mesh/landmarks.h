// Landmarks a person gives for measurements: 3D points, or pixels clicked in
// two or more views, triangulated (DLT, then Gauss-Newton on the
// reprojection error) with a covariance from the pixel sigma and, when
// given, the pose covariances.
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/option_set.h"
#include "core/reconstruction.h"

namespace ento3d {

struct PixelObservation {
  image_t image_id = kInvalidImageId;
  Eigen::Vector2d xy = Eigen::Vector2d::Zero();  // pixels
};

// Covariance of a pose's 6 parameters: rotation (axis-angle, radians, in the
// camera frame, left-multiplied) then translation (mm), of cam_from_world.
using PoseCovariance = Eigen::Matrix<double, 6, 6>;

struct TriangulationOptions {
  // Standard deviation of a clicked pixel.
  double pixel_sigma = 1.0;
  // Gauss-Newton iterations after the DLT.
  int max_iterations = 20;
  // Observations with a reprojection error above this (pixels) after
  // refinement make the landmark fail with a message.
  double max_reprojection_error_px = 10.0;

  bool Check(std::string* error) const;
};

// Its fields, declared once (core/option_set.h): the flags of `ento3d measure`
// and their ranges.
void DescribeOptions(OptionSet<TriangulationOptions>* set);

struct TriangulatedPoint {
  Eigen::Vector3d xyz = Eigen::Vector3d::Zero();
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();  // mm^2
  double mean_reprojection_error_px = 0.0;
  double triangulation_angle_deg = 0.0;  // widest angle between two rays
};

// Throws Error naming `name` when fewer than two views, an unknown image,
// the point behind a camera, the rays nearly parallel (< 1 degree) or the
// reprojection error is too large.
TriangulatedPoint TriangulateLandmark(
    const Reconstruction& reconstruction,
    const std::vector<PixelObservation>& observations,
    const TriangulationOptions& options,
    const std::map<image_t, PoseCovariance>& pose_covariances = {},
    const std::string& name = "landmark");

struct Landmark {
  std::string name;
  bool triangulated = false;
  TriangulatedPoint point;  // covariance zero for a given 3D point
};

struct LandmarkDistance {
  std::string from;
  std::string to;
  double distance_mm = 0.0;
  double sigma_mm = 0.0;  // first-order propagation; 0 when unknown
};

struct LandmarkSet {
  std::vector<Landmark> landmarks;
  std::vector<LandmarkDistance> distances;
};

// Reads a landmarks JSON file:
// {"pixel_sigma": 1.0,
//  "landmarks": [{"name": "head", "xyz": [x, y, z]},
//                {"name": "tail", "views": [{"image": "img_000.png",
//                                            "xy": [u, v]}, ...]}],
//  "distances": [["head", "tail"]],   (absent: every pair)
//  "pose_covariances": {"img_000.png": [36 numbers, row-major]}}  (optional)
// Views are named as in the reconstruction; `reconstruction` may be null
// when every landmark is 3D. Throws FormatError naming the file and entry.
LandmarkSet ReadLandmarks(const std::filesystem::path& path,
                          const Reconstruction* reconstruction,
                          const TriangulationOptions& defaults = {});

}  // namespace ento3d
