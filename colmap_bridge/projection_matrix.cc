#include "colmap_bridge/projection_matrix.h"

#include <cmath>
#include <fstream>

#include <Eigen/LU>
#include <Eigen/QR>

#include "core/error.h"
#include "core/image_io.h"

namespace ento3d {

DecomposedProjection DecomposeProjectionMatrix(const ProjectionMatrix& P_in) {
  ProjectionMatrix P = P_in;
  const double det = P.leftCols<3>().determinant();
  Require(std::isfinite(det) && std::abs(det) > 1e-300 * P.norm(),
          "projection matrix has a singular left 3x3 block (determinant ", det,
          ")");
  // P and -P project alike; pick the sign that makes R a rotation.
  if (det < 0) P = -P;
  const Eigen::Matrix3d M = P.leftCols<3>();
  // RQ from QR: with the row-reversal J, (J M)^T = Q U gives
  // M = (J U^T J) (J Q^T), an upper-triangular times an orthogonal matrix.
  Eigen::Matrix3d J = Eigen::Matrix3d::Zero();
  J(0, 2) = J(1, 1) = J(2, 0) = 1.0;
  const Eigen::HouseholderQR<Eigen::Matrix3d> qr((J * M).transpose());
  const Eigen::Matrix3d Q = qr.householderQ();
  const Eigen::Matrix3d U = qr.matrixQR().triangularView<Eigen::Upper>();
  Eigen::Matrix3d K = J * U.transpose() * J;
  Eigen::Matrix3d R = J * Q.transpose();
  // Make K's diagonal positive: K D and D R with D = diag(sign(K_ii)).
  const Eigen::Vector3d signs(K(0, 0) < 0 ? -1 : 1, K(1, 1) < 0 ? -1 : 1,
                              K(2, 2) < 0 ? -1 : 1);
  K = K * signs.asDiagonal();
  R = signs.asDiagonal() * R;
  // det(M) > 0 and det(K) > 0, so det(R) = +1 up to rounding.
  const Eigen::Vector3d t = K.inverse() * P.col(3);
  DecomposedProjection result;
  result.K = K / K(2, 2);
  result.cam_from_world.rotation = Eigen::Quaterniond(R).normalized();
  result.cam_from_world.translation = t;
  return result;
}

ProjectionMatrix ComposeProjectionMatrix(const Eigen::Matrix3d& K,
                                         const Rigid3& cam_from_world) {
  return K * cam_from_world.ToMatrix();
}

Camera PinholeCameraFromK(const Eigen::Matrix3d& K, int width, int height,
                          double max_skew_ratio, const std::string& source) {
  Require<FormatError>(std::abs(K(0, 1)) <= max_skew_ratio * std::abs(K(0, 0)),
                       source, ": the calibration has skew ", K(0, 1), " (fx ",
                       K(0, 0), "), which a PINHOLE camera cannot represent");
  Require<FormatError>(
      K(1, 0) == 0 && K(2, 0) == 0 && K(2, 1) == 0 && K(2, 2) != 0, source,
      ": K is not upper triangular");
  Camera camera;
  camera.model_id = CameraModelId::kPinhole;
  camera.width = width;
  camera.height = height;
  camera.params = {K(0, 0) / K(2, 2), K(1, 1) / K(2, 2), K(0, 2) / K(2, 2),
                   K(1, 2) / K(2, 2)};
  std::string error;
  Require<FormatError>(camera.Check(&error), source, ": ", error);
  return camera;
}

Eigen::Vector2i ImageSizeOfFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  Require<FileError>(static_cast<bool>(in), path.string(),
                     ": cannot open the image to read its size");
  unsigned char header[24] = {};
  in.read(reinterpret_cast<char*>(header), sizeof(header));
  static const unsigned char kPng[8] = {0x89, 'P',  'N',  'G',
                                        '\r', '\n', 0x1a, '\n'};
  if (in.gcount() == 24 && std::equal(kPng, kPng + 8, header) &&
      std::string(reinterpret_cast<char*>(header) + 12, 4) == "IHDR") {
    auto be32 = [&](int at) {
      return (uint32_t{header[at]} << 24) | (uint32_t{header[at + 1]} << 16) |
             (uint32_t{header[at + 2]} << 8) | uint32_t{header[at + 3]};
    };
    return Eigen::Vector2i(static_cast<int>(be32(16)),
                           static_cast<int>(be32(20)));
  }
  const cv::Mat image = ReadImage(path, ImageReadMode::kUnchanged);
  return Eigen::Vector2i(image.cols, image.rows);
}

}  // namespace ento3d
