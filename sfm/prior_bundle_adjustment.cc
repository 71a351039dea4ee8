#include "sfm/prior_bundle_adjustment.h"

#include <cmath>
#include <sstream>

#include <ceres/ceres.h>

#include "core/error.h"
#include "sfm/bundle_costs.h"
#include "sfm/solver_setup.h"

namespace ento3d {

void DescribeOptions(OptionSet<PriorBundleAdjustmentOptions>* set) {
  using O = PriorBundleAdjustmentOptions;
  set->Add("rotation-sigma-deg", &O::rotation_sigma_deg,
           "Standard deviation of the prior rotations, degrees")
      .Above(0);
  set->Add("position-sigma-mm", &O::position_sigma_mm,
           "Standard deviation of the prior centres, mm (the priors' units)")
      .Above(0);
  set->Add("refine-focal-length", &O::refine_focal_length,
           "Refine the focal length");
  set->Add("refine-principal-point", &O::refine_principal_point,
           "Refine the principal point");
  set->Add("refine-extra-params", &O::refine_extra_params,
           "Refine the distortion parameters");
  set->Add("full-weight-track-length", &O::full_weight_track_length,
           "Track length from which an observation weighs fully (shorter: "
           "sqrt((length - 1) / (this - 1)))")
      .AtLeast(2);
  set->Add("loss", &O::loss,
           "Robust loss on reprojection errors: cauchy, huber or none");
  set->Add("loss-scale-px", &O::loss_scale_px,
           "Scale of the robust loss, pixels")
      .Above(0);
  set->Add("max-iterations", &O::max_iterations,
           "Most solver iterations per adjustment")
      .AtLeast(1);
  set->Add("num-threads", &O::num_threads, "Threads of the solver").AtLeast(1);
  set->Add("flag-factor", &O::flag_factor,
           "Multiple of the median view's residual above which a view is "
           "flagged");
}

bool PriorBundleAdjustmentOptions::Check(std::string* error) const {
  if (!CheckDeclaredRanges(*this, error)) return false;
  if (!IsKnownLoss(loss)) {
    *error = StrCat("loss = ", loss, ": use cauchy, huber or none");
    return false;
  }
  return true;
}

PriorBundleAdjustmentSummary PriorBundleAdjust(
    const std::map<image_t, Rigid3>& priors,
    const PriorBundleAdjustmentOptions& options,
    Reconstruction* reconstruction) {
  std::string error;
  if (!options.Check(&error)) throw OptionError(error);
  Require(reconstruction->NumObservations() > 0,
          "prior adjustment: the model has no observations");
  for (const auto& [id, prior] : priors) {
    Require(
        prior.rotation.coeffs().allFinite() && prior.translation.allFinite(),
        "prior adjustment: the prior of image ", id, " is not finite (NaN?)");
  }
  PriorBundleAdjustmentSummary summary;
  AdjustmentReport& report = summary.report;
  report.before = ComputeResidualStats(*reconstruction);

  // Free pose blocks: Eigen quaternion (x, y, z, w) and translation.
  struct PoseBlock {
    double q[4];
    double t[3];
  };
  std::map<image_t, PoseBlock> poses;
  for (const auto& [id, image] : reconstruction->images()) {
    PoseBlock b;
    const Eigen::Quaterniond q = image.cam_from_world.rotation.normalized();
    b.q[0] = q.x(), b.q[1] = q.y(), b.q[2] = q.z(), b.q[3] = q.w();
    for (int k = 0; k < 3; ++k) b.t[k] = image.cam_from_world.translation[k];
    poses[id] = b;
  }

  ceres::Problem problem;
  std::vector<point3D_t> point_ids;
  for (const auto& [pid, unused] : reconstruction->points3D())
    point_ids.push_back(pid);
  for (const point3D_t pid : point_ids) {
    Point3D& point = reconstruction->point3D(pid);
    const int length = static_cast<int>(point.track.size());
    const double weight = std::sqrt(std::min(
        1.0, (length - 1.0) / (options.full_weight_track_length - 1.0)));
    if (weight <= 0) continue;
    for (const TrackElement& e : point.track) {
      const Image& image = reconstruction->image(e.image_id);
      Camera& camera = reconstruction->camera(image.camera_id);
      PoseBlock& pose = poses[e.image_id];
      VisitCameraModel(camera.model_id, [&](auto m) {
        using Model = decltype(m);
        using Cost = PoseReprojectionCost<Model>;
        problem.AddResidualBlock(
            new ceres::AutoDiffCostFunction<Cost, 2, 4, 3, Model::kNumParams,
                                            3>(
                new Cost(image.points2D[e.point2D_idx].xy, weight)),
            MakeLoss(options.loss, options.loss_scale_px), pose.q, pose.t,
            camera.params.data(), point.xyz.data());
      });
    }
  }
  for (auto& [id, pose] : poses) {
    if (!problem.HasParameterBlock(pose.q)) {
      report.excluded_views.push_back(reconstruction->image(id).name +
                                      ": no observations");
      continue;
    }
    problem.SetManifold(pose.q, new ceres::EigenQuaternionManifold);
    auto prior = priors.find(id);
    if (prior == priors.end()) continue;
    problem.AddResidualBlock(
        new ceres::AutoDiffCostFunction<PosePriorCost, 6, 4, 3>(
            new PosePriorCost(prior->second.rotation, prior->second.Centre(),
                              options.rotation_sigma_deg * M_PI / 180.0,
                              options.position_sigma_mm)),
        nullptr, pose.q, pose.t);
  }
  std::vector<camera_t> camera_ids;
  for (const auto& [cid, unused] : reconstruction->cameras())
    camera_ids.push_back(cid);
  for (const camera_t cid : camera_ids) {
    Camera& camera = reconstruction->camera(cid);
    if (!problem.HasParameterBlock(camera.params.data())) continue;
    HoldParameters(&problem, camera.params.data(),
                   static_cast<int>(camera.params.size()),
                   FixedCameraParams(camera, options.refine_focal_length,
                                     options.refine_principal_point,
                                     options.refine_extra_params));
  }
  SolveAndRecord(options.max_iterations, options.num_threads, &problem,
                 &report);

  for (const auto& [id, pose] : poses) {
    Image& image = reconstruction->image(id);
    image.cam_from_world =
        Rigid3(Eigen::Quaterniond(pose.q[3], pose.q[0], pose.q[1], pose.q[2]),
               Eigen::Vector3d(pose.t[0], pose.t[1], pose.t[2]));
    auto prior = priors.find(id);
    if (prior == priors.end()) continue;
    summary.changes.push_back(
        {image.name,
         RotationDistanceDeg(image.cam_from_world.rotation,
                             prior->second.rotation),
         (image.cam_from_world.Centre() - prior->second.Centre()).norm()});
  }
  FinishAdjustmentReport(options.flag_factor, reconstruction, &report);
  return summary;
}

std::string PriorBundleAdjustmentSummary::FullReport() const {
  std::ostringstream out;
  out.precision(6);
  out << "prior adjustment: " << report.residual_blocks << " residual blocks, "
      << report.iterations << " iterations, " << report.solve_seconds << " s\n"
      << "  reprojection error (px): mean " << report.before.mean_px << " -> "
      << report.after.mean_px << ", median " << report.before.median_px
      << " -> " << report.after.median_px << "\n"
      << "  " << report.termination << "\n";
  double worst_rotation = 0, worst_centre = 0;
  for (const PoseChange& c : changes) {
    worst_rotation = std::max(worst_rotation, c.rotation_deg);
    worst_centre = std::max(worst_centre, c.centre_mm);
  }
  out << "  largest change from the priors: " << worst_rotation << " deg, "
      << worst_centre << " mm\n";
  for (const std::string& v : report.flagged_views)
    out << "  high residuals: " << v << "\n";
  for (const std::string& v : report.excluded_views)
    out << "  excluded: " << v << "\n";
  return out.str();
}

}  // namespace ento3d
