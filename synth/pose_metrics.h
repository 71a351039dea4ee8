// Estimated camera poses scored against the true ones: images matched by
// name, rotation error (degrees) and camera-centre error (mm) per image,
// after an optional similarity alignment of the centres, and the
// reprojection error of true 3D points (estimated pose and camera versus
// true pose and camera).
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/reconstruction.h"
#include "core/rigid3.h"
#include "synth/metric_stats.h"

namespace ento3d {

struct PoseMetricsOptions {
  // Align the estimated camera centres onto the true ones with a Sim3
  // (Umeyama) before scoring; needs at least 3 matched images.
  bool align = false;
  // Fewest matched images an alignment may use (3 is the minimum a Sim3
  // needs; more makes it robust to one bad pose).
  int min_align_images = 3;

  bool Check(std::string* error) const;
};

struct ImagePoseError {
  std::string name;           // the image name both reconstructions share
  double rotation_deg = 0.0;  // angle between estimated and true rotation
  double centre_mm = 0.0;     // distance between the camera centres
  // Mean pixel distance between the projections of the true points through
  // the estimate and through the truth, over the points in front of both
  // cameras and inside the true image; NaN when there are none.
  double reprojection_px = 0.0;
  size_t reprojected_points = 0;  // points used for the above
};

struct PoseMetrics {
  size_t num_truth = 0;                // images in the truth
  size_t num_estimate = 0;             // images in the estimate
  std::vector<std::string> missing;    // true images absent from the estimate
  std::vector<std::string> extra;      // estimated images absent from truth
  bool aligned = false;                // a Sim3 was applied
  Sim3 truth_from_estimate;            // the alignment (identity if none)
  std::vector<ImagePoseError> images;  // matched images, by name
  ErrorStats rotation_deg;
  ErrorStats centre_mm;
  ErrorStats reprojection_px;  // over images with a value
};

// `points` are true 3D points (world frame of the truth, mm) for the
// reprojection error; may be empty. Throws OptionError for bad options and
// Error when no image matches, or when alignment is asked for with fewer
// than min_align_images matches or degenerate centres.
PoseMetrics EvaluatePoses(const Reconstruction& estimate,
                          const Reconstruction& truth,
                          const std::vector<Eigen::Vector3d>& points,
                          const PoseMetricsOptions& options);

}  // namespace ento3d
