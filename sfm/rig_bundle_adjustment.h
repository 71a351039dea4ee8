// Rig-model bundle adjustment: every pose is a function of the rig's few
// physical parameters (core/rig_model.h), estimated together with the shared
// intrinsics and the 3D points from the observations of a Reconstruction.
//
// Gauge: the world frame is the rig's (origin on the pan axis, z along it),
// so rotating the scene about z or sliding it along z changes nothing in the
// images: pan_zero_offset_deg and pan_axis_offset_mm.z are held at their
// priors. Scale likewise: distance_mm is held (the rail step is the only
// other metric cue), so a wrong distance shows up as a scale error.
#pragma once

#include <array>
#include <string>

#include "core/option_set.h"
#include "core/reconstruction.h"
#include "core/rig_model.h"
#include "sfm/adjustment_report.h"

namespace ento3d {

struct RigBundleAdjustmentOptions {
  // Which rig parameters to estimate (the others stay at rig.yaml's values).
  // Off by default: a tilt zero offset is exactly a tilt of the pan axis
  // about y (seen from the specimen's frame), so only one can be estimated.
  bool refine_tilt_zero_offset = false;
  bool refine_tilt_scale = false;
  bool refine_pan_scale = false;
  bool refine_pan_axis_tilt = true;
  bool refine_pan_axis_offset = true;  // x and y; z is gauge
  bool refine_camera_rotation = true;
  // Off by default: a sideways camera offset equals a pan-axis offset along
  // the tilt axis, and vertically, to first order, a camera pitch.
  bool refine_camera_offset = false;
  bool refine_distance = false;  // scale gauge: only with an external scale
  // Intrinsics.
  bool refine_focal_length = true;
  bool refine_principal_point = false;
  bool refine_extra_params = false;  // distortion
  // Weak Gaussian priors on the estimated rig parameters and focal length,
  // centred on rig.yaml's values (0 disables one). The rig is machined to
  // about these tolerances; the priors only decide the directions the
  // images cannot (on few or weak tracks, a pan-axis offset and a camera
  // rotation can trade against each other by centimetres), and are far too
  // loose to bias what the images do determine.
  double prior_sigma_deg = 1.0;     // axis tilts, rotations, zero offsets
  double prior_sigma_mm = 1.0;      // axis and camera offsets, distance
  double prior_sigma_scale = 0.01;  // tilt and pan scales
  double prior_sigma_focal = 0.05;  // a fraction of the focal length
  // A small free correction per view, held near zero by these sigmas
  // (0 disables it): absorbs what the rig model does not describe.
  double per_view_rotation_sigma_deg = 0.0;
  double per_view_position_sigma_mm = 0.0;
  // Robust loss on reprojection errors: "cauchy", "huber" or "none", with
  // its scale in pixels.
  std::string loss = "cauchy";
  double loss_scale_px = 2.0;
  int max_iterations = 100;
  int num_threads = 2;
  // Standard deviations of the estimated parameters from the covariance.
  bool compute_covariance = true;
  // Views whose mean residual exceeds this multiple of the median view's are
  // flagged.
  double flag_factor = 3.0;
  // A refinement is kept only when some estimated parameter moved from
  // rig.yaml's value by at least this many of its standard deviations;
  // otherwise the images do not show that the rig differs from its nominal
  // values, and the nominal rig is kept (points adjusted alone). Checked
  // where the covariance is computed (the refine command's last round); 0
  // keeps every refinement. 3 rather than 2: the largest of about eight
  // changes reaches 1.2-3.0 sigma on exact rigs (docs/tuning.md:
  // RigBundleAdjustmentOptions::min_significance_sigmas).
  double min_significance_sigmas = 3.0;
  // Hold every rig parameter, the camera and the poses, and adjust the 3D
  // points alone (the refine_* switches and per-view corrections are
  // ignored; no covariance).
  bool adjust_points_only = false;

  bool Check(std::string* error) const;
};

// Its settings, declared once (core/option_set.h): the flags of
// `ento3d refine` (with a rig- prefix), its rig.yaml keys and its ranges.
void DescribeOptions(OptionSet<RigBundleAdjustmentOptions>* set);

struct RigBundleAdjustmentSummary {
  AdjustmentReport report;
  RigGeometry initial_geometry, geometry;
  std::array<double, kNumRigGeometryParams> geometry_stddev{};  // 0 = held
  std::array<bool, kNumRigGeometryParams> geometry_refined{};
  std::vector<double> initial_camera_params, camera_params, camera_stddev;
  bool covariance_ok = false;
  // Each estimated parameter's change from the nominal rig in its standard
  // deviations (0 where held or without a covariance), and the largest of
  // them; set by KeepNominalRigUnlessSignificant.
  std::array<double, kNumRigGeometryParams> geometry_change_sigmas{};
  std::vector<double> camera_change_sigmas;
  double largest_change_sigmas = 0;
  // The change was below min_significance_sigmas: the nominal rig was kept
  // (geometry and camera_params are nominal; the rejected estimate stays in
  // estimated_geometry and estimated_camera_params).
  bool kept_nominal = false;
  RigGeometry estimated_geometry;
  std::vector<double> estimated_camera_params;

  // One estimated parameter as the reports list it.
  struct Parameter {
    std::string name;
    double nominal = 0;  // initial value (the nominal rig's, in refine)
    double estimate = 0, stddev = 0, change_sigmas = 0;
    double kept = 0;  // the value handed on
  };
  // The estimated rig parameters, then the camera parameters that moved.
  std::vector<Parameter> EstimatedParameters() const;

  // A readable report: residuals, parameters with standard deviations.
  std::string FullReport() const;
  // The same as JSON: residuals, and per estimated parameter its nominal
  // and estimated values, standard deviation, change in standard
  // deviations and the value kept.
  std::string ToJson() const;
  // The estimated geometry as a rig.yaml "geometry:" fragment to paste.
  std::string GeometryYamlFragment() const;
  // rig.yaml's "camera:" and "geometry:" sections with the estimates put
  // into `base` (the rig that was adjusted), headed by comment lines with
  // each estimated parameter's standard deviation: paste it into rig.yaml
  // to recalibrate the rig for the next specimen.
  std::string RigYamlFragment(const RigConfig& base) const;
};

// Fills summary->geometry_change_sigmas, camera_change_sigmas and
// largest_change_sigmas: |estimate - nominal| / stddev of each estimated
// parameter (0 without a covariance). `nominal_geometry` and
// `nominal_camera` are rig.yaml's values.
void ComputeChangeSigmas(const RigGeometry& nominal_geometry,
                         const std::vector<double>& nominal_camera,
                         RigBundleAdjustmentSummary* summary);

// The significance test of min_significance_sigmas, after an adjustment
// that computed the covariance (`summary`, of `reconstruction`): when no
// estimated parameter moved from `nominal` by that many standard
// deviations, puts the nominal rig's camera and poses back, adjusts the
// points alone on them, and marks the summary (kept_nominal, geometry and
// camera parameters nominal). Sets summary->largest_change_sigmas either
// way. Returns whether the nominal rig was kept.
bool KeepNominalRigUnlessSignificant(const RigConfig& nominal,
                                     const RigBundleAdjustmentOptions& options,
                                     Reconstruction* reconstruction,
                                     RigBundleAdjustmentSummary* summary);

// Adjusts `reconstruction` in place: points, the shared camera (all images
// must share one) and every image's pose, which becomes the rig pose of the
// view its name names ("t1_p05.png" -> tilt 1, pan 5). `rig` gives the
// starting parameters and the view plan. Images that are not rig views or
// have no observations are excluded (listed in the summary). The priors
// on the parameters are centred on `prior_geometry` (the nominal rig, when
// `rig` starts from an earlier round's estimate; null = `rig`'s own) and on
// the focal length of `rig`'s camera. Throws Error for bad options or when
// nothing can be adjusted.
RigBundleAdjustmentSummary RigBundleAdjust(
    const RigModel& rig, const RigBundleAdjustmentOptions& options,
    Reconstruction* reconstruction,
    const RigGeometry* prior_geometry = nullptr);

}  // namespace ento3d
