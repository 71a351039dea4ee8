#include "synth/pose_metrics.h"

#include <cmath>
#include <map>

#include "core/error.h"

namespace ento3d {
namespace {

// Mean reprojection distance over the points in front of both cameras
// that the true camera sees inside its image. Points outside it are left
// out: a scene larger than the view (an over-flight's ground) puts points
// far outside, where the estimate's radial distortion polynomial, fitted
// to the image, sends them anywhere (10^12 px seen).
double ReprojectionPx(const Camera& estimate_camera,
                      const Rigid3& estimate_pose, const Camera& true_camera,
                      const Rigid3& true_pose,
                      const std::vector<Eigen::Vector3d>& points,
                      size_t* used) {
  double sum = 0.0;
  *used = 0;
  for (const Eigen::Vector3d& point : points) {
    Eigen::Vector2d xy_estimate, xy_true;
    if (!estimate_camera.Project(estimate_pose * point, &xy_estimate)) continue;
    if (!true_camera.Project(true_pose * point, &xy_true)) continue;
    if (!(xy_true.x() >= 0 && xy_true.y() >= 0 &&
          xy_true.x() <= true_camera.width &&
          xy_true.y() <= true_camera.height))
      continue;
    sum += (xy_estimate - xy_true).norm();
    ++*used;
  }
  return *used > 0 ? sum / *used : std::nan("");
}

}  // namespace

bool PoseMetricsOptions::Check(std::string* error) const {
  if (min_align_images < 3) {
    *error = StrCat("min_align_images = ", min_align_images,
                    ": a similarity needs at least 3 camera centres");
    return false;
  }
  return true;
}

PoseMetrics EvaluatePoses(const Reconstruction& estimate,
                          const Reconstruction& truth,
                          const std::vector<Eigen::Vector3d>& points,
                          const PoseMetricsOptions& options) {
  std::string why;
  Require<OptionError>(options.Check(&why), "pose metrics: ", why);
  PoseMetrics metrics;
  metrics.num_truth = truth.images().size();
  metrics.num_estimate = estimate.images().size();
  // Matched pairs sorted by name: (estimate image, true image).
  std::map<std::string, std::pair<const Image*, const Image*>> pairs;
  for (const auto& [id, image] : truth.images()) {
    const image_t match = estimate.FindImageByName(image.name);
    if (match == kInvalidImageId) {
      metrics.missing.push_back(image.name);
    } else {
      pairs[image.name] = {&estimate.image(match), &image};
    }
  }
  for (const auto& [id, image] : estimate.images()) {
    if (truth.FindImageByName(image.name) == kInvalidImageId) {
      metrics.extra.push_back(image.name);
    }
  }
  Require(!pairs.empty(), "pose metrics: no image name of the estimate (",
          metrics.num_estimate, " images) appears in the truth (",
          metrics.num_truth, " images)");

  if (options.align) {
    Require(pairs.size() >= static_cast<size_t>(options.min_align_images),
            "pose metrics: alignment needs at least ", options.min_align_images,
            " matched images, got ", pairs.size());
    Eigen::Matrix3Xd source(3, pairs.size()), target(3, pairs.size());
    int k = 0;
    for (const auto& [name, pair] : pairs) {
      source.col(k) = pair.first->ProjectionCentre();
      target.col(k) = pair.second->ProjectionCentre();
      ++k;
    }
    metrics.truth_from_estimate = Sim3::Estimate(source, target);
    metrics.aligned = true;
  }

  std::vector<double> rotation, centre, reprojection;
  for (const auto& [name, pair] : pairs) {
    const Image& est = *pair.first;
    const Image& tru = *pair.second;
    const Rigid3 est_pose =
        metrics.truth_from_estimate.TransformPose(est.cam_from_world);
    ImagePoseError error;
    error.name = name;
    error.rotation_deg =
        RotationDistanceDeg(est_pose.rotation, tru.cam_from_world.rotation);
    error.centre_mm = (est_pose.Centre() - tru.ProjectionCentre()).norm();
    error.reprojection_px = ReprojectionPx(
        estimate.camera(est.camera_id), est_pose, truth.camera(tru.camera_id),
        tru.cam_from_world, points, &error.reprojected_points);
    rotation.push_back(error.rotation_deg);
    centre.push_back(error.centre_mm);
    if (error.reprojected_points > 0)
      reprojection.push_back(error.reprojection_px);
    metrics.images.push_back(error);
  }
  metrics.rotation_deg = Summarize(rotation);
  metrics.centre_mm = Summarize(centre);
  metrics.reprojection_px = Summarize(reprojection);
  return metrics;
}

}  // namespace ento3d
