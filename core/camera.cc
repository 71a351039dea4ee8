#include "core/camera.h"

#include <cmath>

#include <Eigen/Geometry>

#include "core/error.h"

namespace ento3d {

Camera Camera::FromFocalLength(CameraModelId model_id, double focal_length_px,
                               int width, int height) {
  Camera camera;
  camera.model_id = model_id;
  camera.width = width;
  camera.height = height;
  const bool known = VisitCameraModel(model_id, [&](auto model) {
    using Model = decltype(model);
    camera.params.assign(Model::kNumParams, 0.0);
    camera.params[Model::kFocalIndices[0]] = focal_length_px;
    camera.params[Model::kFocalIndices[1]] = focal_length_px;
    camera.params[Model::kPrincipalIndices[0]] = width / 2.0;
    camera.params[Model::kPrincipalIndices[1]] = height / 2.0;
  });
  Require<OptionError>(known, "unknown camera model id ",
                       static_cast<int>(model_id));
  return camera;
}

std::string Camera::ParamsInfo() const {
  std::string info;
  VisitCameraModel(model_id,
                   [&](auto model) { info = decltype(model)::kParamsInfo; });
  return info;
}

double Camera::FocalLengthX() const {
  double f = 0;
  VisitCameraModel(
      model_id, [&](auto m) { f = params.at(decltype(m)::kFocalIndices[0]); });
  return f;
}

double Camera::FocalLengthY() const {
  double f = 0;
  VisitCameraModel(
      model_id, [&](auto m) { f = params.at(decltype(m)::kFocalIndices[1]); });
  return f;
}

double Camera::MeanFocalLength() const {
  return 0.5 * (FocalLengthX() + FocalLengthY());
}

double Camera::PrincipalPointX() const {
  double c = 0;
  VisitCameraModel(model_id, [&](auto m) {
    c = params.at(decltype(m)::kPrincipalIndices[0]);
  });
  return c;
}

double Camera::PrincipalPointY() const {
  double c = 0;
  VisitCameraModel(model_id, [&](auto m) {
    c = params.at(decltype(m)::kPrincipalIndices[1]);
  });
  return c;
}

std::vector<double> Camera::ExtraParams() const {
  std::vector<double> extra;
  VisitCameraModel(model_id, [&](auto m) {
    extra.assign(params.begin() + decltype(m)::kExtraOffset, params.end());
  });
  return extra;
}

bool Camera::HasDistortion() const {
  for (double extra : ExtraParams())
    if (extra != 0.0) return true;
  return false;
}

Eigen::Vector2d Camera::ImgFromCam(const Eigen::Vector2d& uv) const {
  Eigen::Vector2d xy(0, 0);
  VisitCameraModel(model_id, [&](auto model) {
    ento3d::ImgFromCam<decltype(model)>(params.data(), uv.x(), uv.y(), &xy.x(),
                                        &xy.y());
  });
  return xy;
}

Eigen::Vector2d Camera::CamFromImg(const Eigen::Vector2d& xy) const {
  Eigen::Vector2d uv(0, 0);
  VisitCameraModel(model_id, [&](auto model) {
    ento3d::CamFromImg<decltype(model)>(params.data(), xy.x(), xy.y(), &uv.x(),
                                        &uv.y());
  });
  return uv;
}

Eigen::Vector2d Camera::Distort(const Eigen::Vector2d& uv) const {
  Eigen::Vector2d out = uv;
  VisitCameraModel(model_id, [&](auto model) {
    using Model = decltype(model);
    double du, dv;
    Model::Distortion(params.data() + Model::kExtraOffset, uv.x(), uv.y(), &du,
                      &dv);
    out = uv + Eigen::Vector2d(du, dv);
  });
  return out;
}

Eigen::Vector2d Camera::Undistort(const Eigen::Vector2d& uv_distorted) const {
  Eigen::Vector2d out = uv_distorted;
  VisitCameraModel(model_id, [&](auto model) {
    using Model = decltype(model);
    internal::IterativeUndistortion<Model>(params.data() + Model::kExtraOffset,
                                           &out.x(), &out.y());
  });
  return out;
}

bool Camera::Project(const Eigen::Vector3d& point_in_cam,
                     Eigen::Vector2d* xy) const {
  if (!(point_in_cam.z() > 0)) return false;
  *xy = ImgFromCam(point_in_cam.head<2>() / point_in_cam.z());
  return true;
}

Eigen::Vector3d Camera::RayFromPixel(const Eigen::Vector2d& xy) const {
  return CamFromImg(xy).homogeneous();
}

Eigen::Matrix3d Camera::CalibrationMatrix() const {
  Eigen::Matrix3d k = Eigen::Matrix3d::Identity();
  k(0, 0) = FocalLengthX();
  k(1, 1) = FocalLengthY();
  k(0, 2) = PrincipalPointX();
  k(1, 2) = PrincipalPointY();
  return k;
}

bool Camera::Check(std::string* error) const {
  const int expected = CameraModelNumParams(model_id);
  if (expected < 0) {
    *error = StrCat("unknown camera model id ", static_cast<int>(model_id));
    return false;
  }
  if (static_cast<int>(params.size()) != expected) {
    *error = StrCat(ModelName(), " takes ", expected, " parameters (",
                    ParamsInfo(), "), got ", params.size());
    return false;
  }
  if (width <= 0 || height <= 0) {
    *error = StrCat("image size ", width, "x", height, " must be positive");
    return false;
  }
  for (size_t i = 0; i < params.size(); ++i) {
    if (!std::isfinite(params[i])) {
      *error = StrCat("parameter ", i, " is not finite");
      return false;
    }
  }
  if (!(FocalLengthX() > 0) || !(FocalLengthY() > 0)) {
    *error = StrCat("focal length must be positive, got ", FocalLengthX());
    return false;
  }
  return true;
}

void Camera::CheckOrThrow(const std::string& context) const {
  std::string error;
  if (!Check(&error)) throw OptionError(StrCat(context, ": ", error));
}

}  // namespace ento3d
