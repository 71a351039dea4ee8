// Camera models with COLMAP's model ids, names and parameter order, so that
// cameras pass through COLMAP's database and model files unchanged.
//
// Image coordinates follow COLMAP: the origin is the top-left corner of the
// top-left pixel, so that pixel (col, row) has its centre at (col+0.5,
// row+0.5). `u, v` are normalised camera coordinates (X/Z, Y/Z).
//
// Each model is a struct of static templated functions so that Ceres cost
// functions (sfm/) can evaluate them on Jets.
#pragma once

#include <cmath>
#include <string>
#include <vector>

namespace ento3d {

enum class CameraModelId : int {
  kInvalid = -1,
  kSimplePinhole = 0,
  kPinhole = 1,
  kSimpleRadial = 2,
  kRadial = 3,
  kOpenCV = 4,
  kOpenCVFisheye = 5,
  kFullOpenCV = 6,
};

namespace internal {
// Maps distorted normalised coordinates back to undistorted ones by Newton
// iteration on the model's forward distortion (as COLMAP does).
template <typename Model>
void IterativeUndistortion(const double* extra, double* u, double* v);
}  // namespace internal

// f, cx, cy
struct SimplePinholeModel {
  static constexpr CameraModelId kId = CameraModelId::kSimplePinhole;
  static constexpr int kNumParams = 3;
  static constexpr const char* kName = "SIMPLE_PINHOLE";
  static constexpr const char* kParamsInfo = "f, cx, cy";
  static constexpr int kFocalIndices[2] = {0, 0};
  static constexpr int kPrincipalIndices[2] = {1, 2};
  static constexpr int kExtraOffset = 3;  // first distortion parameter

  template <typename T>
  static void Distortion(const T*, T, T, T* du, T* dv) {
    *du = T(0);
    *dv = T(0);
  }
};

// fx, fy, cx, cy
struct PinholeModel {
  static constexpr CameraModelId kId = CameraModelId::kPinhole;
  static constexpr int kNumParams = 4;
  static constexpr const char* kName = "PINHOLE";
  static constexpr const char* kParamsInfo = "fx, fy, cx, cy";
  static constexpr int kFocalIndices[2] = {0, 1};
  static constexpr int kPrincipalIndices[2] = {2, 3};
  static constexpr int kExtraOffset = 4;

  template <typename T>
  static void Distortion(const T*, T, T, T* du, T* dv) {
    *du = T(0);
    *dv = T(0);
  }
};

// f, cx, cy, k
struct SimpleRadialModel {
  static constexpr CameraModelId kId = CameraModelId::kSimpleRadial;
  static constexpr int kNumParams = 4;
  static constexpr const char* kName = "SIMPLE_RADIAL";
  static constexpr const char* kParamsInfo = "f, cx, cy, k";
  static constexpr int kFocalIndices[2] = {0, 0};
  static constexpr int kPrincipalIndices[2] = {1, 2};
  static constexpr int kExtraOffset = 3;

  template <typename T>
  static void Distortion(const T* extra, T u, T v, T* du, T* dv) {
    const T radial = extra[0] * (u * u + v * v);
    *du = u * radial;
    *dv = v * radial;
  }
};

// f, cx, cy, k1, k2
struct RadialModel {
  static constexpr CameraModelId kId = CameraModelId::kRadial;
  static constexpr int kNumParams = 5;
  static constexpr const char* kName = "RADIAL";
  static constexpr const char* kParamsInfo = "f, cx, cy, k1, k2";
  static constexpr int kFocalIndices[2] = {0, 0};
  static constexpr int kPrincipalIndices[2] = {1, 2};
  static constexpr int kExtraOffset = 3;

  template <typename T>
  static void Distortion(const T* extra, T u, T v, T* du, T* dv) {
    const T r2 = u * u + v * v;
    const T radial = extra[0] * r2 + extra[1] * r2 * r2;
    *du = u * radial;
    *dv = v * radial;
  }
};

// fx, fy, cx, cy, k1, k2, p1, p2
struct OpenCVModel {
  static constexpr CameraModelId kId = CameraModelId::kOpenCV;
  static constexpr int kNumParams = 8;
  static constexpr const char* kName = "OPENCV";
  static constexpr const char* kParamsInfo = "fx, fy, cx, cy, k1, k2, p1, p2";
  static constexpr int kFocalIndices[2] = {0, 1};
  static constexpr int kPrincipalIndices[2] = {2, 3};
  static constexpr int kExtraOffset = 4;

  template <typename T>
  static void Distortion(const T* extra, T u, T v, T* du, T* dv) {
    const T k1 = extra[0], k2 = extra[1], p1 = extra[2], p2 = extra[3];
    const T u2 = u * u, v2 = v * v, uv = u * v, r2 = u2 + v2;
    const T radial = k1 * r2 + k2 * r2 * r2;
    *du = u * radial + T(2) * p1 * uv + p2 * (r2 + T(2) * u2);
    *dv = v * radial + T(2) * p2 * uv + p1 * (r2 + T(2) * v2);
  }
};

// fx, fy, cx, cy, k1, k2, k3, k4 (equidistant fisheye)
struct OpenCVFisheyeModel {
  static constexpr CameraModelId kId = CameraModelId::kOpenCVFisheye;
  static constexpr int kNumParams = 8;
  static constexpr const char* kName = "OPENCV_FISHEYE";
  static constexpr const char* kParamsInfo = "fx, fy, cx, cy, k1, k2, k3, k4";
  static constexpr int kFocalIndices[2] = {0, 1};
  static constexpr int kPrincipalIndices[2] = {2, 3};
  static constexpr int kExtraOffset = 4;

  template <typename T>
  static void Distortion(const T* extra, T u, T v, T* du, T* dv) {
    using std::atan;
    using std::sqrt;
    const T r2 = u * u + v * v;
    if (r2 < T(1e-16)) {
      *du = T(0);
      *dv = T(0);
      return;
    }
    const T r = sqrt(r2);
    const T theta = atan(r);
    const T t2 = theta * theta, t4 = t2 * t2, t6 = t4 * t2, t8 = t4 * t4;
    const T theta_d = theta * (T(1) + extra[0] * t2 + extra[1] * t4 +
                               extra[2] * t6 + extra[3] * t8);
    const T scale = theta_d / r - T(1);
    *du = u * scale;
    *dv = v * scale;
  }
};

// fx, fy, cx, cy, k1, k2, p1, p2, k3, k4, k5, k6
struct FullOpenCVModel {
  static constexpr CameraModelId kId = CameraModelId::kFullOpenCV;
  static constexpr int kNumParams = 12;
  static constexpr const char* kName = "FULL_OPENCV";
  static constexpr const char* kParamsInfo =
      "fx, fy, cx, cy, k1, k2, p1, p2, k3, k4, k5, k6";
  static constexpr int kFocalIndices[2] = {0, 1};
  static constexpr int kPrincipalIndices[2] = {2, 3};
  static constexpr int kExtraOffset = 4;

  template <typename T>
  static void Distortion(const T* extra, T u, T v, T* du, T* dv) {
    const T k1 = extra[0], k2 = extra[1], p1 = extra[2], p2 = extra[3];
    const T k3 = extra[4], k4 = extra[5], k5 = extra[6], k6 = extra[7];
    const T u2 = u * u, v2 = v * v, uv = u * v, r2 = u2 + v2;
    const T r4 = r2 * r2, r6 = r4 * r2;
    const T radial = (T(1) + k1 * r2 + k2 * r4 + k3 * r6) /
                     (T(1) + k4 * r2 + k5 * r4 + k6 * r6);
    *du = u * radial + T(2) * p1 * uv + p2 * (r2 + T(2) * u2) - u;
    *dv = v * radial + T(2) * p2 * uv + p1 * (r2 + T(2) * v2) - v;
  }
};

// Normalised camera coordinates -> pixels, distortion included.
template <typename Model, typename T>
void ImgFromCam(const T* params, T u, T v, T* x, T* y) {
  T du, dv;
  Model::Distortion(params + Model::kExtraOffset, u, v, &du, &dv);
  *x = params[Model::kFocalIndices[0]] * (u + du) +
       params[Model::kPrincipalIndices[0]];
  *y = params[Model::kFocalIndices[1]] * (v + dv) +
       params[Model::kPrincipalIndices[1]];
}

// Pixels -> normalised camera coordinates, distortion removed.
template <typename Model>
void CamFromImg(const double* params, double x, double y, double* u,
                double* v) {
  *u = (x - params[Model::kPrincipalIndices[0]]) /
       params[Model::kFocalIndices[0]];
  *v = (y - params[Model::kPrincipalIndices[1]]) /
       params[Model::kFocalIndices[1]];
  internal::IterativeUndistortion<Model>(params + Model::kExtraOffset, u, v);
}

// Calls visitor(Model{}) for the model with this id; returns false for an
// unknown id. Lets generic code dispatch once instead of switching everywhere.
template <typename Visitor>
bool VisitCameraModel(CameraModelId id, Visitor&& visitor) {
  switch (id) {
    case CameraModelId::kSimplePinhole:
      visitor(SimplePinholeModel{});
      return true;
    case CameraModelId::kPinhole:
      visitor(PinholeModel{});
      return true;
    case CameraModelId::kSimpleRadial:
      visitor(SimpleRadialModel{});
      return true;
    case CameraModelId::kRadial:
      visitor(RadialModel{});
      return true;
    case CameraModelId::kOpenCV:
      visitor(OpenCVModel{});
      return true;
    case CameraModelId::kOpenCVFisheye:
      visitor(OpenCVFisheyeModel{});
      return true;
    case CameraModelId::kFullOpenCV:
      visitor(FullOpenCVModel{});
      return true;
    default:
      return false;
  }
}

// "SIMPLE_RADIAL" -> kSimpleRadial; kInvalid when unknown.
CameraModelId CameraModelIdFromName(const std::string& name);
// kSimpleRadial -> "SIMPLE_RADIAL"; "UNKNOWN" when invalid.
std::string CameraModelName(CameraModelId id);
// Number of parameters; -1 when invalid.
int CameraModelNumParams(CameraModelId id);
// The names of all supported models, for help texts and error messages.
std::vector<std::string> SupportedCameraModelNames();

namespace internal {

template <typename Model>
void IterativeUndistortion(const double* extra, double* u, double* v) {
  // Newton's method on f(p) = p + d(p) - p_distorted with a numeric Jacobian,
  // as in COLMAP: converges in a few steps for realistic distortion.
  constexpr int kMaxIterations = 100;
  constexpr double kMaxStepNorm = 1e-10;
  constexpr double kRelativeStep = 1e-6;
  const double x0 = *u, y0 = *v;
  double x = x0, y = y0;
  for (int i = 0; i < kMaxIterations; ++i) {
    const double step_x = std::max(1e-12, std::abs(kRelativeStep * x));
    const double step_y = std::max(1e-12, std::abs(kRelativeStep * y));
    double dx, dy, dx0, dy0, dx1, dy1, dx2, dy2;
    Model::Distortion(extra, x, y, &dx, &dy);
    Model::Distortion(extra, x - step_x, y, &dx0, &dy0);
    Model::Distortion(extra, x + step_x, y, &dx1, &dy1);
    const double j00 = 1.0 + (dx1 - dx0) / (2 * step_x);
    const double j10 = (dy1 - dy0) / (2 * step_x);
    Model::Distortion(extra, x, y - step_y, &dx0, &dy0);
    Model::Distortion(extra, x, y + step_y, &dx2, &dy2);
    const double j01 = (dx2 - dx0) / (2 * step_y);
    const double j11 = 1.0 + (dy2 - dy0) / (2 * step_y);
    const double fx = x + dx - x0, fy = y + dy - y0;
    const double det = j00 * j11 - j01 * j10;
    if (std::abs(det) < 1e-300) break;
    const double sx = (j11 * fx - j01 * fy) / det;
    const double sy = (-j10 * fx + j00 * fy) / det;
    x -= sx;
    y -= sy;
    if (sx * sx + sy * sy < kMaxStepNorm * kMaxStepNorm) break;
  }
  *u = x;
  *v = y;
}

}  // namespace internal
}  // namespace ento3d
