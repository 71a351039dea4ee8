#include "core/rig_model.h"

#include <cstdio>

#include "core/error.h"
#include "core/reconstruction.h"

namespace ento3d {
namespace {

bool Fail(std::string* error, const std::string& message) {
  *error = message;
  return false;
}

bool AllFinite(const std::vector<double>& values) {
  for (double v : values) {
    if (!std::isfinite(v)) return false;
  }
  return true;
}

}  // namespace

bool RigConfig::Check(std::string* error) const {
  const CameraModelId model_id = CameraModelIdFromName(camera.model);
  if (model_id == CameraModelId::kInvalid) {
    std::string names;
    for (const std::string& n : SupportedCameraModelNames()) names += " " + n;
    return Fail(error, StrCat("camera.model: unknown model '", camera.model,
                              "'; use one of:", names));
  }
  if (camera.width <= 0 || camera.height <= 0) {
    return Fail(error, StrCat("camera.width/height: image size ", camera.width,
                              "x", camera.height, " must be positive"));
  }
  if (!(camera.focal_length_mm > 0)) {
    return Fail(error, StrCat("camera.focal_length_mm: must be positive, got ",
                              camera.focal_length_mm));
  }
  if (!(camera.pixel_size_mm > 0)) {
    return Fail(error, StrCat("camera.pixel_size_mm: must be positive, got ",
                              camera.pixel_size_mm));
  }
  if (!camera.principal_point_offset_px.allFinite() ||
      !AllFinite(camera.distortion)) {
    return Fail(
        error,
        "camera: principal_point_offset_px and distortion must be finite");
  }
  int extra = 0;
  VisitCameraModel(model_id, [&](auto m) {
    extra = decltype(m)::kNumParams - decltype(m)::kExtraOffset;
  });
  if (!camera.distortion.empty() &&
      static_cast<int>(camera.distortion.size()) != extra) {
    return Fail(error, StrCat("camera.distortion: ", camera.model, " takes ",
                              extra, " distortion parameters, got ",
                              camera.distortion.size()));
  }
  const auto packed = PackRigGeometry(geometry);
  for (int i = 0; i < kNumRigGeometryParams; ++i) {
    if (!std::isfinite(packed[i])) {
      return Fail(error, StrCat("geometry.", RigGeometryParamName(i),
                                ": not a finite number"));
    }
  }
  if (!(geometry.distance_mm > 0)) {
    return Fail(error, StrCat("geometry.distance_mm: must be positive, got ",
                              geometry.distance_mm));
  }
  if (!(geometry.tilt_scale > 0) || !(geometry.pan_scale > 0)) {
    return Fail(error, "geometry.tilt_scale/pan_scale: must be positive");
  }
  if (geometry.rail_step_mm < 0) {
    return Fail(error,
                StrCat("geometry.rail_step_mm: must not be negative, got ",
                       geometry.rail_step_mm));
  }
  if (acquisition.tilts_deg.empty()) {
    return Fail(error, "acquisition.tilts_deg: needs at least one tilt");
  }
  for (double tilt : acquisition.tilts_deg) {
    if (!std::isfinite(tilt) || std::abs(tilt) >= 90.0) {
      return Fail(error, StrCat("acquisition.tilts_deg: tilt ", tilt,
                                " must lie strictly between -90 and 90"));
    }
  }
  if (acquisition.pan_count <= 0) {
    return Fail(error, StrCat("acquisition.pan_count: must be positive, got ",
                              acquisition.pan_count));
  }
  if (!std::isfinite(acquisition.pan_step_deg) ||
      !std::isfinite(acquisition.first_pan_deg)) {
    return Fail(error,
                "acquisition.pan_step_deg/first_pan_deg: must be finite");
  }
  if (acquisition.focus_slices <= 0) {
    return Fail(error,
                StrCat("acquisition.focus_slices: must be positive, got ",
                       acquisition.focus_slices));
  }
  if (acquisition.reference_slice < 0 ||
      acquisition.reference_slice >= acquisition.focus_slices) {
    return Fail(error, StrCat("acquisition.reference_slice: ",
                              acquisition.reference_slice, " is outside 0..",
                              acquisition.focus_slices - 1));
  }
  const double closest = geometry.distance_mm -
                         (acquisition.focus_slices - 1) * geometry.rail_step_mm;
  if (!(closest > 0)) {
    return Fail(
        error,
        StrCat("geometry.rail_step_mm: ", acquisition.focus_slices,
               " slices of ", geometry.rail_step_mm,
               " mm would move the camera past the rotation centre (distance ",
               geometry.distance_mm, " mm)"));
  }
  if (!(uncertainty.rotation_deg > 0) || !(uncertainty.position_mm > 0)) {
    return Fail(error,
                "uncertainty.rotation_deg/position_mm: must be positive");
  }
  return true;
}

std::array<double, kNumRigGeometryParams> PackRigGeometry(
    const RigGeometry& g) {
  std::array<double, kNumRigGeometryParams> p{};
  p[kRigDistance] = g.distance_mm;
  p[kRigTiltZeroOffset] = g.tilt_zero_offset_deg;
  p[kRigTiltScale] = g.tilt_scale;
  p[kRigPanZeroOffset] = g.pan_zero_offset_deg;
  p[kRigPanScale] = g.pan_scale;
  p[kRigPanAxisTiltX] = g.pan_axis_tilt_deg.x();
  p[kRigPanAxisTiltY] = g.pan_axis_tilt_deg.y();
  p[kRigPanAxisOffsetX] = g.pan_axis_offset_mm.x();
  p[kRigPanAxisOffsetY] = g.pan_axis_offset_mm.y();
  p[kRigPanAxisOffsetZ] = g.pan_axis_offset_mm.z();
  p[kRigCameraRotationX] = g.camera_rotation_deg.x();
  p[kRigCameraRotationY] = g.camera_rotation_deg.y();
  p[kRigCameraRotationZ] = g.camera_rotation_deg.z();
  p[kRigCameraOffsetX] = g.camera_offset_mm.x();
  p[kRigCameraOffsetY] = g.camera_offset_mm.y();
  p[kRigRailStep] = g.rail_step_mm;
  p[kRigRailDirectionX] = g.rail_direction_deg.x();
  p[kRigRailDirectionY] = g.rail_direction_deg.y();
  return p;
}

RigGeometry UnpackRigGeometry(
    const std::array<double, kNumRigGeometryParams>& p) {
  RigGeometry g;
  g.distance_mm = p[kRigDistance];
  g.tilt_zero_offset_deg = p[kRigTiltZeroOffset];
  g.tilt_scale = p[kRigTiltScale];
  g.pan_zero_offset_deg = p[kRigPanZeroOffset];
  g.pan_scale = p[kRigPanScale];
  g.pan_axis_tilt_deg = {p[kRigPanAxisTiltX], p[kRigPanAxisTiltY]};
  g.pan_axis_offset_mm = {p[kRigPanAxisOffsetX], p[kRigPanAxisOffsetY],
                          p[kRigPanAxisOffsetZ]};
  g.camera_rotation_deg = {p[kRigCameraRotationX], p[kRigCameraRotationY],
                           p[kRigCameraRotationZ]};
  g.camera_offset_mm = {p[kRigCameraOffsetX], p[kRigCameraOffsetY]};
  g.rail_step_mm = p[kRigRailStep];
  g.rail_direction_deg = {p[kRigRailDirectionX], p[kRigRailDirectionY]};
  return g;
}

const char* RigGeometryParamName(int index) {
  static const char* kNames[kNumRigGeometryParams] = {"distance_mm",
                                                      "tilt_zero_offset_deg",
                                                      "tilt_scale",
                                                      "pan_zero_offset_deg",
                                                      "pan_scale",
                                                      "pan_axis_tilt_deg.x",
                                                      "pan_axis_tilt_deg.y",
                                                      "pan_axis_offset_mm.x",
                                                      "pan_axis_offset_mm.y",
                                                      "pan_axis_offset_mm.z",
                                                      "camera_rotation_deg.x",
                                                      "camera_rotation_deg.y",
                                                      "camera_rotation_deg.z",
                                                      "camera_offset_mm.x",
                                                      "camera_offset_mm.y",
                                                      "rail_step_mm",
                                                      "rail_direction_deg.x",
                                                      "rail_direction_deg.y"};
  if (index < 0 || index >= kNumRigGeometryParams) return "unknown";
  return kNames[index];
}

RigModel::RigModel(RigConfig config) : config_(std::move(config)) {
  std::string error;
  if (!config_.Check(&error)) throw OptionError("rig: " + error);
  const RigAcquisition& a = config_.acquisition;
  for (size_t t = 0; t < a.tilts_deg.size(); ++t) {
    for (int p = 0; p < a.pan_count; ++p) {
      RigView view;
      view.tilt_index = static_cast<int>(t);
      view.pan_index = p;
      view.index = view.tilt_index * a.pan_count + p;
      view.tilt_deg = a.tilts_deg[t];
      view.pan_deg = a.first_pan_deg + p * a.pan_step_deg;
      char name[32];
      std::snprintf(name, sizeof(name), "t%d_p%02d", view.tilt_index, p);
      view.name = name;
      views_.push_back(view);
    }
  }
}

Camera RigModel::MakeCamera() const {
  const RigCamera& c = config_.camera;
  Camera camera = Camera::FromFocalLength(CameraModelIdFromName(c.model),
                                          c.FocalLengthPx(), c.width, c.height);
  camera.camera_id = 1;
  camera.has_prior_focal_length = true;
  VisitCameraModel(camera.model_id, [&](auto m) {
    using Model = decltype(m);
    camera.params[Model::kPrincipalIndices[0]] +=
        c.principal_point_offset_px.x();
    camera.params[Model::kPrincipalIndices[1]] +=
        c.principal_point_offset_px.y();
    for (size_t i = 0; i < c.distortion.size(); ++i) {
      camera.params[Model::kExtraOffset + i] = c.distortion[i];
    }
  });
  return camera;
}

Rigid3 RigModel::CamFromWorld(double tilt_deg, double pan_deg,
                              double slice) const {
  const auto packed = PackRigGeometry(config_.geometry);
  Eigen::Matrix3d rotation;
  Eigen::Vector3d translation;
  RigCamFromWorld<double>(packed.data(), tilt_deg, pan_deg, slice, &rotation,
                          &translation);
  return Rigid3(Eigen::Quaterniond(rotation), translation);
}

Reconstruction RigModel::MakeReconstruction(
    double slice, const std::string& extension) const {
  Reconstruction reconstruction;
  reconstruction.AddCamera(MakeCamera());
  for (const RigView& view : views_) {
    Image image;
    image.image_id = static_cast<image_t>(view.index + 1);
    image.name = view.name + extension;
    image.camera_id = 1;
    image.cam_from_world = CamFromWorld(view, slice);
    reconstruction.AddImage(image);
  }
  return reconstruction;
}

}  // namespace ento3d
