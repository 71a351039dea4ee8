#include "sfm/rig_bundle_adjustment.h"

#include <cmath>
#include <map>
#include <memory>
#include <numeric>
#include <set>
#include <sstream>

#include <ceres/ceres.h>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/logging.h"
#include "core/rig_config_io.h"
#include "sfm/bundle_costs.h"
#include "sfm/rig_view_cost.h"
#include "sfm/solver_setup.h"

namespace ento3d {
namespace {

constexpr double kDegToRad = M_PI / 180.0;

// Indices of the packed geometry that stay at their prior values.
std::vector<int> FixedGeometry(const RigBundleAdjustmentOptions& o) {
  if (o.adjust_points_only) {
    std::vector<int> all(kNumRigGeometryParams);
    std::iota(all.begin(), all.end(), 0);
    return all;
  }
  std::vector<int> fixed = {kRigPanZeroOffset, kRigPanAxisOffsetZ, kRigRailStep,
                            kRigRailDirectionX, kRigRailDirectionY};
  auto hold = [&](bool refine, std::initializer_list<int> indices) {
    if (!refine) fixed.insert(fixed.end(), indices);
  };
  hold(o.refine_distance, {kRigDistance});
  hold(o.refine_tilt_zero_offset, {kRigTiltZeroOffset});
  hold(o.refine_tilt_scale, {kRigTiltScale});
  hold(o.refine_pan_scale, {kRigPanScale});
  hold(o.refine_pan_axis_tilt, {kRigPanAxisTiltX, kRigPanAxisTiltY});
  hold(o.refine_pan_axis_offset, {kRigPanAxisOffsetX, kRigPanAxisOffsetY});
  hold(o.refine_camera_rotation,
       {kRigCameraRotationX, kRigCameraRotationY, kRigCameraRotationZ});
  hold(o.refine_camera_offset, {kRigCameraOffsetX, kRigCameraOffsetY});
  std::sort(fixed.begin(), fixed.end());
  return fixed;
}

// A per-view correction: angle-axis (3) and translation (3).
using Correction = std::array<double, 6>;

Rigid3 CorrectedPose(const Rigid3& rig_pose, const Correction& c) {
  const Eigen::Vector3d aa(c[0], c[1], c[2]);
  const double angle = aa.norm();
  const Eigen::Quaterniond r =
      angle > 0 ? Eigen::Quaterniond(Eigen::AngleAxisd(angle, aa / angle))
                : Eigen::Quaterniond::Identity();
  return Rigid3(r, Eigen::Vector3d(c[3], c[4], c[5])) * rig_pose;
}

// The weight (1 / sigma) of the prior on each packed geometry parameter.
std::vector<double> GeometryPriorWeights(const RigBundleAdjustmentOptions& o) {
  auto weight = [](double sigma) { return sigma > 0 ? 1.0 / sigma : 0.0; };
  std::vector<double> w(kNumRigGeometryParams, weight(o.prior_sigma_deg));
  for (int i :
       {kRigDistance, kRigPanAxisOffsetX, kRigPanAxisOffsetY,
        kRigPanAxisOffsetZ, kRigCameraOffsetX, kRigCameraOffsetY, kRigRailStep})
    w[i] = weight(o.prior_sigma_mm);
  for (int i : {kRigTiltScale, kRigPanScale})
    w[i] = weight(o.prior_sigma_scale);
  return w;
}

}  // namespace

void DescribeOptions(OptionSet<RigBundleAdjustmentOptions>* set) {
  using O = RigBundleAdjustmentOptions;
  set->Add("refine-tilt-zero-offset", &O::refine_tilt_zero_offset,
           "Estimate the tilt zero offset (trades against the pan axis tilt)");
  set->Add("refine-tilt-scale", &O::refine_tilt_scale,
           "Estimate the tilt scale");
  set->Add("refine-pan-scale", &O::refine_pan_scale, "Estimate the pan scale");
  set->Add("refine-pan-axis-tilt", &O::refine_pan_axis_tilt,
           "Estimate the pan axis tilt (x and y)");
  set->Add("refine-pan-axis-offset", &O::refine_pan_axis_offset,
           "Estimate the pan axis offset (x and y; z is gauge)");
  set->Add("refine-camera-rotation", &O::refine_camera_rotation,
           "Estimate the camera's rotation on the rig");
  set->Add("refine-camera-offset", &O::refine_camera_offset,
           "Estimate the camera's offset on the rig (trades against the pan "
           "axis offset and the camera pitch)");
  set->Add("refine-distance", &O::refine_distance,
           "Estimate the camera distance (the scale gauge: only with an "
           "external scale)");
  set->Add("refine-focal-length", &O::refine_focal_length,
           "Estimate the focal length");
  set->Add("refine-principal-point", &O::refine_principal_point,
           "Estimate the principal point");
  set->Add("refine-extra-params", &O::refine_extra_params,
           "Estimate the distortion parameters");
  set->Add("prior-sigma-deg", &O::prior_sigma_deg,
           "Prior standard deviation of the axis tilts, rotations and zero "
           "offsets, degrees (0: no prior)")
      .AtLeast(0);
  set->Add("prior-sigma-mm", &O::prior_sigma_mm,
           "Prior standard deviation of the axis and camera offsets and the "
           "distance, mm (0: no prior)")
      .AtLeast(0);
  set->Add("prior-sigma-scale", &O::prior_sigma_scale,
           "Prior standard deviation of the tilt and pan scales (0: no "
           "prior)")
      .AtLeast(0);
  set->Add("prior-sigma-focal", &O::prior_sigma_focal,
           "Prior standard deviation of the focal length, as a fraction of "
           "it (0: no prior)")
      .AtLeast(0);
  set->Add("per-view-rotation-sigma-deg", &O::per_view_rotation_sigma_deg,
           "Standard deviation of a free rotation per view, degrees (0: "
           "off; both per-view sigmas or neither)")
      .AtLeast(0);
  set->Add("per-view-position-sigma-mm", &O::per_view_position_sigma_mm,
           "Standard deviation of a free shift per view, mm (0: off; both "
           "per-view sigmas or neither)")
      .AtLeast(0);
  set->Add("loss", &O::loss,
           "Robust loss on reprojection errors: cauchy, huber or none");
  set->Add("loss-scale-px", &O::loss_scale_px,
           "Scale of the robust loss, pixels")
      .Above(0);
  set->Add("max-iterations", &O::max_iterations,
           "Most solver iterations per adjustment")
      .AtLeast(1);
  set->Add("num-threads", &O::num_threads, "Threads of the solver").AtLeast(1);
  set->Add("compute-covariance", &O::compute_covariance,
           "Standard deviations of the estimated parameters from the "
           "covariance (the last round)");
  set->Add("flag-factor", &O::flag_factor,
           "Multiple of the median view's mean residual above which a view "
           "is flagged");
  set->Add("min-significance", &O::min_significance_sigmas,
           "Keep the nominal rig unless some parameter moved by at least "
           "this many standard deviations (0: keep every change)")
      .AtLeast(0);
  set->Add("adjust-points-only", &O::adjust_points_only,
           "Hold the rig, the camera and the poses; adjust the 3D points "
           "alone");
}

bool RigBundleAdjustmentOptions::Check(std::string* error) const {
  if (!CheckDeclaredRanges(*this, error)) return false;
  if (!IsKnownLoss(loss)) {
    *error = StrCat("loss = ", loss, ": use cauchy, huber or none");
    return false;
  }
  if ((per_view_rotation_sigma_deg > 0) != (per_view_position_sigma_mm > 0)) {
    *error =
        StrCat("per-view-rotation-sigma-deg = ", per_view_rotation_sigma_deg,
               ", per-view-position-sigma-mm = ", per_view_position_sigma_mm,
               ": set both (or both 0 = off)");
    return false;
  }
  return true;
}

RigBundleAdjustmentSummary RigBundleAdjust(
    const RigModel& rig, const RigBundleAdjustmentOptions& options,
    Reconstruction* reconstruction, const RigGeometry* prior_geometry) {
  std::string error;
  if (!options.Check(&error)) throw OptionError(error);
  Require(reconstruction->cameras().size() == 1,
          "rig adjustment: expects one shared camera, got ",
          reconstruction->cameras().size());
  RigBundleAdjustmentSummary summary;
  AdjustmentReport& report = summary.report;
  report.before = ComputeResidualStats(*reconstruction);

  // Which rig view each image is.
  std::map<std::string, const RigView*> views_by_name;
  for (const RigView& v : rig.views()) views_by_name[v.name] = &v;
  std::map<image_t, const RigView*> view_of;
  std::map<image_t, long> observations;
  for (const auto& [id, point] : reconstruction->points3D()) {
    for (const TrackElement& e : point.track) ++observations[e.image_id];
  }
  for (const auto& [id, image] : reconstruction->images()) {
    const std::string stem = image.name.substr(0, image.name.find_last_of('.'));
    auto it = views_by_name.find(stem);
    if (it == views_by_name.end()) {
      report.excluded_views.push_back(image.name +
                                      ": not a view of the rig plan");
    } else if (observations[id] == 0) {
      report.excluded_views.push_back(image.name + ": no observations");
    } else {
      view_of[id] = it->second;
    }
  }
  Require(!view_of.empty(),
          "rig adjustment: no image with observations is a rig view");
  // At a single tilt the pan axis's tilt and the camera's mounting rotation
  // compose into one fixed rotation: estimating both is degenerate.
  std::set<double> tilts;
  for (const auto& [id, view] : view_of) tilts.insert(view->tilt_deg);
  Require<OptionError>(
      tilts.size() > 1 || options.adjust_points_only ||
          !(options.refine_pan_axis_tilt && options.refine_camera_rotation),
      "rig adjustment: all ", view_of.size(), " adjusted views are at tilt ",
      *tilts.begin(),
      " deg, where the pan axis's tilt and the camera's mounting rotation "
      "are one and the same rotation; add views at a second tilt, hold one "
      "of the two, or use --refiner prior");

  Camera& camera =
      reconstruction->camera(reconstruction->cameras().begin()->first);
  summary.initial_geometry = rig.config().geometry;
  summary.initial_camera_params = camera.params;
  std::array<double, kNumRigGeometryParams> geometry =
      PackRigGeometry(rig.config().geometry);
  const double slice = rig.config().acquisition.reference_slice;
  const bool corrections =
      options.per_view_rotation_sigma_deg > 0 && !options.adjust_points_only;
  const bool refine_focal =
      options.refine_focal_length && !options.adjust_points_only;
  std::map<image_t, Correction> correction;

  // Declared before the problem, whose cost functions point into it.
  std::map<image_t, std::unique_ptr<RigViewPose>> view_poses;
  ceres::Problem problem;
  std::vector<point3D_t> point_ids;
  for (const auto& [pid, unused] : reconstruction->points3D())
    point_ids.push_back(pid);
  for (const point3D_t pid : point_ids) {
    Point3D& point = reconstruction->point3D(pid);
    for (const TrackElement& e : point.track) {
      auto view = view_of.find(e.image_id);
      if (view == view_of.end()) continue;
      const Eigen::Vector2d& xy =
          reconstruction->image(e.image_id).points2D[e.point2D_idx].xy;
      const RigView& v = *view->second;
      VisitCameraModel(camera.model_id, [&](auto m) {
        using Model = decltype(m);
        using Cost = RigReprojectionCost<Model>;
        if (corrections) {
          Cost* cost = new Cost(xy, v.tilt_deg, v.pan_deg, slice, 1.0);
          auto* f =
              new ceres::AutoDiffCostFunction<Cost, 2, kNumRigGeometryParams,
                                              Model::kNumParams, 3, 6>(cost);
          Correction& c =
              correction.try_emplace(e.image_id, Correction{}).first->second;
          problem.AddResidualBlock(
              f, MakeLoss(options.loss, options.loss_scale_px), geometry.data(),
              camera.params.data(), point.xyz.data(), c.data());
        } else {
          std::unique_ptr<RigViewPose>& pose = view_poses[e.image_id];
          if (!pose)
            pose = std::make_unique<RigViewPose>(v.tilt_deg, v.pan_deg, slice);
          auto* f = new RigViewReprojectionCost<Model>(pose.get(), xy, 1.0);
          problem.AddResidualBlock(
              f, MakeLoss(options.loss, options.loss_scale_px), geometry.data(),
              camera.params.data(), point.xyz.data());
        }
      });
    }
  }
  for (auto& [id, c] : correction) {
    problem.AddResidualBlock(
        new ceres::AutoDiffCostFunction<CorrectionPriorCost, 6, 6>(
            new CorrectionPriorCost(
                options.per_view_rotation_sigma_deg * kDegToRad,
                options.per_view_position_sigma_mm)),
        nullptr, c.data());
  }
  // Weak priors on the rig parameters and the focal length (see options).
  const auto prior = PackRigGeometry(
      prior_geometry != nullptr ? *prior_geometry : rig.config().geometry);
  problem.AddResidualBlock(
      new DiagonalPriorCost(std::vector<double>(prior.begin(), prior.end()),
                            GeometryPriorWeights(options)),
      nullptr, geometry.data());
  const std::vector<double> nominal_camera = rig.MakeCamera().params;
  if (options.prior_sigma_focal > 0 && refine_focal &&
      nominal_camera.size() == camera.params.size()) {
    std::vector<double> weight(camera.params.size(), 0.0);
    VisitCameraModel(camera.model_id, [&](auto m) {
      for (int i : decltype(m)::kFocalIndices)
        weight[i] = 1.0 / (options.prior_sigma_focal * nominal_camera[i]);
    });
    problem.AddResidualBlock(new DiagonalPriorCost(nominal_camera, weight),
                             nullptr, camera.params.data());
  }
  const std::vector<int> fixed_geometry = FixedGeometry(options);
  HoldParameters(&problem, geometry.data(), kNumRigGeometryParams,
                 fixed_geometry);
  const bool points_only = options.adjust_points_only;
  const std::vector<int> fixed_camera = FixedCameraParams(
      camera, refine_focal, options.refine_principal_point && !points_only,
      options.refine_extra_params && !points_only);
  HoldParameters(&problem, camera.params.data(),
                 static_cast<int>(camera.params.size()), fixed_camera);
  const bool usable = SolveAndRecord(options.max_iterations,
                                     options.num_threads, &problem, &report);

  for (int i = 0; i < kNumRigGeometryParams; ++i) {
    summary.geometry_refined[i] =
        std::find(fixed_geometry.begin(), fixed_geometry.end(), i) ==
        fixed_geometry.end();
  }
  summary.camera_stddev.assign(camera.params.size(), 0.0);
  if (options.compute_covariance && usable && !points_only) {
    ceres::Covariance::Options cov_options;
    cov_options.num_threads = options.num_threads;
    cov_options.algorithm_type = ceres::SPARSE_QR;
    ceres::Covariance covariance(cov_options);
    std::vector<std::pair<const double*, const double*>> blocks = {
        {geometry.data(), geometry.data()},
        {camera.params.data(), camera.params.data()}};
    if (problem.IsParameterBlockConstant(camera.params.data()))
      blocks.pop_back();
    if (covariance.Compute(blocks, &problem)) {
      std::vector<double> g(kNumRigGeometryParams * kNumRigGeometryParams);
      covariance.GetCovarianceBlock(geometry.data(), geometry.data(), g.data());
      for (int i = 0; i < kNumRigGeometryParams; ++i) {
        summary.geometry_stddev[i] =
            std::sqrt(std::max(0.0, g[i * kNumRigGeometryParams + i]));
      }
      if (blocks.size() == 2) {
        const size_t n = camera.params.size();
        std::vector<double> c(n * n);
        covariance.GetCovarianceBlock(camera.params.data(),
                                      camera.params.data(), c.data());
        for (size_t i = 0; i < n; ++i)
          summary.camera_stddev[i] = std::sqrt(std::max(0.0, c[i * n + i]));
      }
      summary.covariance_ok = true;
    } else {
      LogWarning(
          "rig adjustment: covariance is rank deficient; no standard "
          "deviations");
    }
  }

  // Write the poses back from the adjusted rig.
  RigConfig adjusted = rig.config();
  adjusted.geometry = UnpackRigGeometry(geometry);
  const RigModel adjusted_rig(adjusted);
  for (const auto& [id, view] : view_of) {
    Rigid3 pose = adjusted_rig.CamFromWorld(*view, slice);
    auto c = correction.find(id);
    if (c != correction.end()) pose = CorrectedPose(pose, c->second);
    reconstruction->image(id).cam_from_world = pose;
  }
  summary.geometry = summary.estimated_geometry = adjusted.geometry;
  summary.camera_params = summary.estimated_camera_params = camera.params;
  FinishAdjustmentReport(options.flag_factor, reconstruction, &report);
  return summary;
}

void ComputeChangeSigmas(const RigGeometry& nominal_geometry,
                         const std::vector<double>& nominal_camera,
                         RigBundleAdjustmentSummary* summary) {
  RigBundleAdjustmentSummary& s = *summary;
  s.geometry_change_sigmas.fill(0);
  s.camera_change_sigmas.assign(s.estimated_camera_params.size(), 0);
  s.largest_change_sigmas = 0;
  if (!s.covariance_ok) return;
  auto change = [&](double estimate, double nominal, double sigma) {
    const double k = sigma > 0 ? std::abs(estimate - nominal) / sigma : 0;
    s.largest_change_sigmas = std::max(s.largest_change_sigmas, k);
    return k;
  };
  const auto nominal = PackRigGeometry(nominal_geometry),
             estimate = PackRigGeometry(s.estimated_geometry);
  for (int i = 0; i < kNumRigGeometryParams; ++i) {
    if (!s.geometry_refined[i]) continue;
    s.geometry_change_sigmas[i] =
        change(estimate[i], nominal[i], s.geometry_stddev[i]);
  }
  for (size_t i = 0; i < s.camera_change_sigmas.size() &&
                     i < s.camera_stddev.size() && i < nominal_camera.size();
       ++i) {
    s.camera_change_sigmas[i] = change(s.estimated_camera_params[i],
                                       nominal_camera[i], s.camera_stddev[i]);
  }
}

bool KeepNominalRigUnlessSignificant(const RigConfig& nominal,
                                     const RigBundleAdjustmentOptions& options,
                                     Reconstruction* reconstruction,
                                     RigBundleAdjustmentSummary* summary) {
  const RigModel nominal_rig(nominal);
  const std::vector<double> nominal_camera = nominal_rig.MakeCamera().params;
  ComputeChangeSigmas(nominal.geometry, nominal_camera, summary);
  if (!summary->covariance_ok || !(options.min_significance_sigmas > 0) ||
      summary->largest_change_sigmas >= options.min_significance_sigmas) {
    return false;
  }
  reconstruction->camera(reconstruction->cameras().begin()->first).params =
      nominal_camera;
  RigBundleAdjustmentOptions hold = options;
  hold.adjust_points_only = true;
  const RigBundleAdjustmentSummary held =
      RigBundleAdjust(nominal_rig, hold, reconstruction, &nominal.geometry);
  // The residuals are those of the model handed on: after the points-only
  // adjustment on the nominal rig.
  summary->report.after = held.report.after;
  summary->report.views = held.report.views;
  summary->report.flagged_views = held.report.flagged_views;
  summary->report.solve_seconds += held.report.solve_seconds;
  summary->geometry = nominal.geometry;
  summary->camera_params = nominal_camera;
  summary->kept_nominal = true;
  return true;
}

std::vector<RigBundleAdjustmentSummary::Parameter>
RigBundleAdjustmentSummary::EstimatedParameters() const {
  std::vector<Parameter> parameters;
  const auto initial = PackRigGeometry(initial_geometry),
             estimate = PackRigGeometry(estimated_geometry),
             kept = PackRigGeometry(geometry);
  for (int i = 0; i < kNumRigGeometryParams; ++i) {
    if (!geometry_refined[i]) continue;
    parameters.push_back({RigGeometryParamName(i), initial[i], estimate[i],
                          geometry_stddev[i], geometry_change_sigmas[i],
                          kept[i]});
  }
  auto at = [](const std::vector<double>& v, size_t i, double otherwise) {
    return i < v.size() ? v[i] : otherwise;
  };
  for (size_t i = 0;
       i < estimated_camera_params.size() && i < initial_camera_params.size();
       ++i) {
    if (estimated_camera_params[i] == initial_camera_params[i]) continue;
    parameters.push_back({"camera param " + std::to_string(i),
                          initial_camera_params[i], estimated_camera_params[i],
                          at(camera_stddev, i, 0),
                          at(camera_change_sigmas, i, 0),
                          at(camera_params, i, estimated_camera_params[i])});
  }
  return parameters;
}

std::string RigBundleAdjustmentSummary::FullReport() const {
  std::ostringstream out;
  out.precision(6);
  out << "rig adjustment: " << report.residual_blocks << " observations, "
      << report.iterations << " iterations, " << report.solve_seconds << " s\n"
      << "  reprojection error (px): mean " << report.before.mean_px << " -> "
      << report.after.mean_px << ", median " << report.before.median_px
      << " -> " << report.after.median_px << ", p90 " << report.before.p90_px
      << " -> " << report.after.p90_px << "\n"
      << "  " << report.termination << "\n";
  // One parameter: start -> estimate +- sigma (change from nominal).
  for (const Parameter& p : EstimatedParameters()) {
    out << "  " << p.name << ": " << p.nominal << " -> " << p.estimate;
    if (covariance_ok)
      out << " +- " << p.stddev << " (" << p.change_sigmas << " sigma)";
    out << "\n";
  }
  if (covariance_ok) {
    out << "  largest change from the nominal rig: " << largest_change_sigmas
        << " sigma";
    if (kept_nominal) {
      out << ": not significant, the estimate is discarded and the nominal "
             "rig kept (points adjusted alone)";
    }
    out << "\n";
  }
  for (const std::string& v : report.flagged_views)
    out << "  high residuals: " << v << "\n";
  for (const std::string& v : report.excluded_views)
    out << "  excluded: " << v << "\n";
  return out.str();
}

std::string RigBundleAdjustmentSummary::ToJson() const {
  nlohmann::ordered_json j;
  auto residuals = [](const ResidualStats& r) {
    return nlohmann::ordered_json{{"mean_px", r.mean_px},
                                  {"median_px", r.median_px},
                                  {"p90_px", r.p90_px}};
  };
  j["observations"] = report.residual_blocks;
  j["iterations"] = report.iterations;
  j["solve_seconds"] = report.solve_seconds;
  j["reprojection_before"] = residuals(report.before);
  j["reprojection_after"] = residuals(report.after);
  j["covariance_ok"] = covariance_ok;
  j["largest_change_sigmas"] = largest_change_sigmas;
  j["kept_nominal"] = kept_nominal;
  nlohmann::ordered_json params = nlohmann::ordered_json::array();
  for (const Parameter& p : EstimatedParameters()) {
    nlohmann::ordered_json entry{
        {"name", p.name}, {"nominal", p.nominal}, {"estimate", p.estimate}};
    if (covariance_ok) {
      entry["stddev"] = p.stddev;
      entry["change_sigmas"] = p.change_sigmas;
    }
    entry["kept"] = p.kept;
    params.push_back(std::move(entry));
  }
  j["parameters"] = std::move(params);
  j["flagged_views"] = report.flagged_views;
  j["excluded_views"] = report.excluded_views;
  return j.dump(2) + "\n";
}

std::string RigBundleAdjustmentSummary::GeometryYamlFragment() const {
  // The geometry section of a full rig.yaml with these values.
  RigConfig config;
  config.geometry = geometry;
  const std::string yaml = RigConfigToYaml(config);
  const size_t begin = yaml.find("geometry:");
  const size_t end = yaml.find("acquisition:");
  return yaml.substr(begin, end - begin);
}

std::string RigBundleAdjustmentSummary::RigYamlFragment(
    const RigConfig& base) const {
  RigConfig config = base;
  config.geometry = geometry;
  Camera camera;
  camera.model_id = CameraModelIdFromName(base.camera.model);
  camera.width = base.camera.width;
  camera.height = base.camera.height;
  camera.params = camera_params;
  std::string error;
  if (camera.Check(&error)) {
    config.camera.focal_length_mm =
        camera.MeanFocalLength() * base.camera.pixel_size_mm;
    config.camera.principal_point_offset_px =
        Eigen::Vector2d(camera.PrincipalPointX() - 0.5 * camera.width,
                        camera.PrincipalPointY() - 0.5 * camera.height);
    config.camera.distortion = camera.ExtraParams();
  }
  std::ostringstream out;
  out.precision(6);
  out << "# estimated by ento3d refine --refiner rig; one standard "
         "deviation:\n";
  const auto values = PackRigGeometry(geometry);
  for (int i = 0; i < kNumRigGeometryParams; ++i) {
    if (!geometry_refined[i]) continue;
    out << "#   " << RigGeometryParamName(i) << " = " << values[i];
    if (covariance_ok) out << " +- " << geometry_stddev[i];
    out << "\n";
  }
  if (covariance_ok && !camera_stddev.empty() && camera_stddev[0] > 0) {
    out << "#   focal length (px) = " << camera_params[0] << " +- "
        << camera_stddev[0] << "\n";
  }
  const std::string yaml = RigConfigToYaml(config);
  const size_t begin = yaml.find("camera:");
  const size_t end = yaml.find("acquisition:");
  out << yaml.substr(begin, end - begin);
  return out.str();
}

}  // namespace ento3d
