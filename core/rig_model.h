// The analytic turntable rig model (docs/methods.md §1), generalised so that a
// real rig's small deviations are parameters.
//
// Nominal model (the paper): for tilt φ and pan θ the camera centre in the
// world is C = d·[cosφ cosθ, cosφ sinθ, sinφ] and it looks at the origin with
// the image's up direction toward +z, i.e. t = -R·C with
// R = R_wc · Ry(φ) · Rz(-θ). (The paper writes Rx(φ); with its t the tilt is a
// rotation about the horizontal axis perpendicular to the viewing direction,
// which is y once the pan is undone, so we name it Ry.) K = [f/μ, 0, W/2;
// 0, f/μ, H/2; 0, 0, 1].
//
// The physical chain behind it, in which every deviation is a parameter:
//   world (specimen, pan stage) --pan θ about z, then pan-axis tilt and
//   offset--> tilt stage --tilt φ about y--> lab --camera mount (distance,
//   lateral offset, rotation error) and rail position--> camera.
// World frame: millimetres, origin on the pan axis at the rig's centre of
// rotation, z along the pan axis.
#pragma once

#include <array>
#include <cmath>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/camera.h"
#include "core/rigid3.h"

namespace ento3d {

class Reconstruction;

// The camera and lens; one set of intrinsics for every view.
struct RigCamera {
  // COLMAP camera model (SIMPLE_PINHOLE, PINHOLE, SIMPLE_RADIAL, RADIAL,
  // OPENCV, OPENCV_FISHEYE, FULL_OPENCV).
  std::string model = "SIMPLE_RADIAL";
  // Image size in pixels (the reference paper's Canon 70D at 5 MP).
  int width = 2736;
  int height = 1824;
  // Focal length of the lens in millimetres (the paper's 65 mm macro).
  double focal_length_mm = 65.0;
  // Pixel pitch in millimetres at this resolution (22.5 mm sensor / 2736 px).
  double pixel_size_mm = 0.00822;
  // Principal point offset from the image centre, in pixels.
  Eigen::Vector2d principal_point_offset_px = Eigen::Vector2d::Zero();
  // Distortion parameters after f (or fx, fy), cx, cy, in the model's order;
  // empty means all zero.
  std::vector<double> distortion;

  double FocalLengthPx() const { return focal_length_mm / pixel_size_mm; }
};

// The rig's mechanics. All angle and offset deviations default to zero, which
// gives the paper's nominal model.
struct RigGeometry {
  // Distance from the rotation centre to the camera centre at focus slice 0.
  double distance_mm = 150.0;
  // True tilt = tilt_scale * commanded tilt + tilt_zero_offset_deg.
  double tilt_zero_offset_deg = 0.0;
  double tilt_scale = 1.0;
  // True pan = pan_scale * commanded pan + pan_zero_offset_deg.
  double pan_zero_offset_deg = 0.0;
  double pan_scale = 1.0;
  // Tilt of the pan axis against the tilt stage: rotations about the
  // stage's x and y axes, in degrees.
  Eigen::Vector2d pan_axis_tilt_deg = Eigen::Vector2d::Zero();
  // Offset of the pan axis (its centre point) from the tilt axis, in the tilt
  // stage's frame, in millimetres.
  Eigen::Vector3d pan_axis_offset_mm = Eigen::Vector3d::Zero();
  // Camera mounting error: small rotations about the camera's x (pitch),
  // y (yaw) and z (roll) axes, in degrees.
  Eigen::Vector3d camera_rotation_deg = Eigen::Vector3d::Zero();
  // Lateral offset of the camera centre from the line through the rotation
  // centre, along the camera's x and y axes, in millimetres.
  Eigen::Vector2d camera_offset_mm = Eigen::Vector2d::Zero();
  // Distance the camera moves toward the specimen per focus slice.
  double rail_step_mm = 1.0;
  // Deviation of the rail from the nominal optical axis: rotations about the
  // camera's x and y axes, in degrees.
  Eigen::Vector2d rail_direction_deg = Eigen::Vector2d::Zero();
};

// What the rig shoots.
struct RigAcquisition {
  // Commanded tilt angles, in degrees (the paper: -45, 0, 45).
  std::vector<double> tilts_deg = {-45.0, 0.0, 45.0};
  // Pan angles are first_pan_deg + k * pan_step_deg for k < pan_count.
  double first_pan_deg = 0.0;
  double pan_step_deg = 18.0;
  int pan_count = 20;
  // Focus slices per view (the camera steps along the rail between them).
  int focus_slices = 10;
  // The slice that fused (all-in-focus) images are registered to.
  int reference_slice = 0;
};

// A priori uncertainty of the rig's poses, for prior-weighted adjustment.
struct RigUncertainty {
  double rotation_deg = 1.0;  // One standard deviation per view.
  double position_mm = 1.0;   // One standard deviation of the camera centre.
};

// Everything rig.yaml holds (see rig_config_io.h for the file).
struct RigConfig {
  RigCamera camera;
  RigGeometry geometry;
  RigAcquisition acquisition;
  RigUncertainty uncertainty;

  // False with the reason when a value is out of range (negative distance,
  // zero pixel size, unknown camera model, ...). Names the key.
  bool Check(std::string* error) const;
};

// One view of the acquisition plan.
struct RigView {
  int index = 0;  // tilt_index * pan_count + pan_index
  int tilt_index = 0;
  int pan_index = 0;
  double tilt_deg = 0.0;  // commanded
  double pan_deg = 0.0;   // commanded
  std::string name;       // "t0_p00": the file stem of its images and masks
};

// Geometry packed as a flat parameter block (for Ceres in sfm/), in this
// order. Angles in degrees, lengths in millimetres.
enum RigGeometryParam {
  kRigDistance = 0,
  kRigTiltZeroOffset,
  kRigTiltScale,
  kRigPanZeroOffset,
  kRigPanScale,
  kRigPanAxisTiltX,
  kRigPanAxisTiltY,
  kRigPanAxisOffsetX,
  kRigPanAxisOffsetY,
  kRigPanAxisOffsetZ,
  kRigCameraRotationX,
  kRigCameraRotationY,
  kRigCameraRotationZ,
  kRigCameraOffsetX,
  kRigCameraOffsetY,
  kRigRailStep,
  kRigRailDirectionX,
  kRigRailDirectionY,
  kNumRigGeometryParams
};

std::array<double, kNumRigGeometryParams> PackRigGeometry(const RigGeometry& g);
RigGeometry UnpackRigGeometry(
    const std::array<double, kNumRigGeometryParams>& p);
// Human-readable names of the packed parameters ("pan_axis_offset_mm.x").
const char* RigGeometryParamName(int index);

// cam_from_world of the rig for commanded angles and a (possibly fractional)
// focus slice. Templated so Ceres can differentiate through it; writes the
// rotation matrix (row-major) and translation.
template <typename T>
void RigCamFromWorld(const T* geometry, T tilt_deg, T pan_deg, T slice,
                     Eigen::Matrix<T, 3, 3>* rotation,
                     Eigen::Matrix<T, 3, 1>* translation);

class RigModel {
 public:
  // Throws OptionError when config.Check() fails.
  explicit RigModel(RigConfig config);

  const RigConfig& config() const { return config_; }
  // The shared camera (camera_id 1).
  Camera MakeCamera() const;
  // The acquisition plan: tilt-major, pan-minor.
  const std::vector<RigView>& views() const { return views_; }

  Rigid3 CamFromWorld(double tilt_deg, double pan_deg, double slice) const;
  Rigid3 CamFromWorld(const RigView& view, double slice) const {
    return CamFromWorld(view.tilt_deg, view.pan_deg, slice);
  }
  // At the reference slice.
  Rigid3 CamFromWorld(const RigView& view) const {
    return CamFromWorld(view, config_.acquisition.reference_slice);
  }

  // One camera and one image per view (image_id = view index + 1, named
  // view.name + extension), posed at `slice`; no points.
  Reconstruction MakeReconstruction(
      double slice, const std::string& extension = ".png") const;

 private:
  RigConfig config_;
  std::vector<RigView> views_;
};

// ---------------------------------------------------------------------------
// Implementation of the templated pose chain.

namespace internal {
template <typename T>
Eigen::Matrix<T, 3, 3> RotationAboutAxis(int axis, T angle_rad) {
  using std::cos;
  using std::sin;
  const T c = cos(angle_rad), s = sin(angle_rad);
  Eigen::Matrix<T, 3, 3> r = Eigen::Matrix<T, 3, 3>::Identity();
  const int i = (axis + 1) % 3, j = (axis + 2) % 3;
  r(i, i) = c;
  r(i, j) = -s;
  r(j, i) = s;
  r(j, j) = c;
  return r;
}
// Camera axes in the lab frame at zero tilt: the camera sits on +x looking
// at the origin, image x along +y and image y along -z (down).
template <typename T>
Eigen::Matrix<T, 3, 3> CamFromLabNominal() {
  Eigen::Matrix<T, 3, 3> r;
  r << T(0), T(1), T(0), T(0), T(0), T(-1), T(-1), T(0), T(0);
  return r;
}
}  // namespace internal

template <typename T>
void RigCamFromWorld(const T* g, T tilt_deg, T pan_deg, T slice,
                     Eigen::Matrix<T, 3, 3>* rotation,
                     Eigen::Matrix<T, 3, 1>* translation) {
  using internal::RotationAboutAxis;
  const T deg = T(M_PI / 180.0);
  const T tilt = (g[kRigTiltScale] * tilt_deg + g[kRigTiltZeroOffset]) * deg;
  const T pan = (g[kRigPanScale] * pan_deg + g[kRigPanZeroOffset]) * deg;

  // World -> tilt stage: pan (the camera's azimuth grows with θ, so the
  // specimen turns by -θ), then the pan axis's tilt and offset.
  const Eigen::Matrix<T, 3, 3> pan_mount =
      RotationAboutAxis<T>(0, g[kRigPanAxisTiltX] * deg) *
      RotationAboutAxis<T>(1, g[kRigPanAxisTiltY] * deg);
  const Eigen::Matrix<T, 3, 3> stage_from_world =
      pan_mount * RotationAboutAxis<T>(2, -pan);
  const Eigen::Matrix<T, 3, 1> pan_offset(
      g[kRigPanAxisOffsetX], g[kRigPanAxisOffsetY], g[kRigPanAxisOffsetZ]);
  // Tilt stage -> lab.
  const Eigen::Matrix<T, 3, 3> lab_from_stage = RotationAboutAxis<T>(1, tilt);

  // Lab -> camera. The nominal camera axes, then the mounting error.
  const Eigen::Matrix<T, 3, 3> nominal = internal::CamFromLabNominal<T>();
  const Eigen::Matrix<T, 3, 3> mount_error =
      RotationAboutAxis<T>(2, g[kRigCameraRotationZ] * deg) *
      RotationAboutAxis<T>(1, g[kRigCameraRotationY] * deg) *
      RotationAboutAxis<T>(0, g[kRigCameraRotationX] * deg);
  const Eigen::Matrix<T, 3, 3> cam_from_lab = mount_error * nominal;
  // Camera centre in the lab: on +x at the distance, offset sideways in the
  // nominal camera axes, then moved along the rail toward the specimen.
  const Eigen::Matrix<T, 3, 1> offset_in_cam(g[kRigCameraOffsetX],
                                             g[kRigCameraOffsetY], T(0));
  const Eigen::Matrix<T, 3, 1> rail_in_cam =
      RotationAboutAxis<T>(0, g[kRigRailDirectionX] * deg) *
      RotationAboutAxis<T>(1, g[kRigRailDirectionY] * deg) *
      Eigen::Matrix<T, 3, 1>(T(0), T(0), T(1));
  const Eigen::Matrix<T, 3, 1> centre_in_lab =
      Eigen::Matrix<T, 3, 1>(g[kRigDistance], T(0), T(0)) +
      nominal.transpose() *
          (offset_in_cam + slice * g[kRigRailStep] * rail_in_cam);

  // Compose: x_cam = cam_from_lab (lab_from_stage (stage_from_world x +
  // pan_offset) - centre_in_lab).
  *rotation = cam_from_lab * lab_from_stage * stage_from_world;
  *translation = cam_from_lab * (lab_from_stage * pan_offset - centre_in_lab);
}

}  // namespace ento3d
