// A camera: COLMAP model id, image size and parameters in COLMAP's order.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/camera_models.h"
#include "core/types.h"

namespace ento3d {

struct Camera {
  camera_t camera_id = kInvalidCameraId;
  CameraModelId model_id = CameraModelId::kInvalid;
  int width = 0;
  int height = 0;
  std::vector<double> params;  // In the model's order (camera_models.h).
  // True when the focal length is known a priori (COLMAP's
  // prior_focal_length column).
  bool has_prior_focal_length = false;

  // A camera with the model's parameters set from a focal length in pixels,
  // the principal point at the image centre and zero distortion.
  static Camera FromFocalLength(CameraModelId model_id, double focal_length_px,
                                int width, int height);

  std::string ModelName() const { return CameraModelName(model_id); }
  std::string ParamsInfo() const;

  // Mean of fx and fy (one value for single-focal models).
  double MeanFocalLength() const;
  double FocalLengthX() const;
  double FocalLengthY() const;
  double PrincipalPointX() const;
  double PrincipalPointY() const;
  // Parameters after the focal lengths and principal point.
  std::vector<double> ExtraParams() const;
  // Some distortion parameter is non-zero (else pixels are K times the
  // normalised coordinates, which hot loops use directly).
  bool HasDistortion() const;

  // Normalised camera coordinates -> pixels (distortion applied).
  Eigen::Vector2d ImgFromCam(const Eigen::Vector2d& uv) const;
  // Pixels -> normalised camera coordinates (distortion removed).
  Eigen::Vector2d CamFromImg(const Eigen::Vector2d& xy) const;
  // Applies / removes only the distortion on normalised coordinates.
  Eigen::Vector2d Distort(const Eigen::Vector2d& uv) const;
  Eigen::Vector2d Undistort(const Eigen::Vector2d& uv_distorted) const;

  // Projects a point in camera coordinates; false when it is behind the
  // camera (z <= 0), and then `xy` is left unchanged.
  bool Project(const Eigen::Vector3d& point_in_cam, Eigen::Vector2d* xy) const;
  // The viewing ray through a pixel, in camera coordinates, with z = 1.
  Eigen::Vector3d RayFromPixel(const Eigen::Vector2d& xy) const;

  // The 3x3 calibration matrix, ignoring distortion.
  Eigen::Matrix3d CalibrationMatrix() const;

  // False (and the reason) when the model is unknown, the parameter count
  // does not match it, the size is not positive, or a value is not finite.
  bool Check(std::string* error) const;
  // Throws OptionError with the reason from Check(), prefixed by `context`.
  void CheckOrThrow(const std::string& context) const;
};

}  // namespace ento3d
