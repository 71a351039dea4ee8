// COLMAP 3.8's SQLite database (database.db): cameras, images with pose
// priors, keypoints, descriptors, raw matches and verified two-view
// geometries. Written with exactly the schema `colmap database_creator`
// makes, so that COLMAP opens our files as its own; opening checks the
// schema and rejects files from other programs or other COLMAP versions.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "core/camera.h"
#include "core/rigid3.h"
#include "core/types.h"

namespace ento3d {

namespace internal {
class SqliteConnection;
}

// COLMAP's pair id: kMaxNumImages * id1 + id2 with id1 < id2.
using image_pair_t = uint64_t;
inline constexpr uint64_t kColmapMaxNumImages = 2147483647;
image_pair_t PairIdFromImagePair(image_t image_id1, image_t image_id2);
std::pair<image_t, image_t> ImagePairFromPairId(image_pair_t pair_id);

struct DatabaseImage {
  image_t image_id = kInvalidImageId;  // kInvalidImageId: assign a new id
  std::string name;                    // relative to the images folder
  camera_t camera_id = kInvalidCameraId;
  // Prior rotation of cam_from_world (prior_qw..qz); empty when NULL.
  std::optional<Eigen::Quaterniond> prior_rotation;
  // Prior camera centre in world coordinates (prior_tx..tz). COLMAP 3.8
  // reads prior_t as the camera's position (spatial_matcher, model_aligner's
  // database input, GPS priors), not as cam_from_world's translation, so
  // this is what we store. Empty when NULL.
  std::optional<Eigen::Vector3d> prior_position;
};

// Keypoints as COLMAP stores them: one float32 row per keypoint.
struct FeatureKeypoints {
  // 2 (x, y), 4 (x, y, scale, orientation) or 6 (x, y, a11, a12, a21, a22;
  // what colmap 3.8's extractor writes).
  int cols = 6;
  std::vector<float> values;  // row-major, size() * cols values
  size_t size() const { return cols > 0 ? values.size() / cols : 0; }
  Eigen::Vector2d xy(size_t i) const {
    return Eigen::Vector2d(values[i * cols], values[i * cols + 1]);
  }
};

// SIFT descriptors: one row of 128 uint8 per keypoint.
inline constexpr int kDescriptorDim = 128;
struct FeatureDescriptors {
  std::vector<uint8_t> values;  // row-major, size() * 128 values
  size_t size() const { return values.size() / kDescriptorDim; }
};

struct FeatureMatch {
  point2D_t point2D_idx1 = kInvalidPoint2DIdx;
  point2D_t point2D_idx2 = kInvalidPoint2DIdx;
  bool operator==(const FeatureMatch& o) const {
    return point2D_idx1 == o.point2D_idx1 && point2D_idx2 == o.point2D_idx2;
  }
};
using FeatureMatches = std::vector<FeatureMatch>;

// COLMAP's TwoViewGeometry::ConfigurationType.
enum class TwoViewConfig : int {
  kUndefined = 0,
  kDegenerate = 1,
  kCalibrated = 2,
  kUncalibrated = 3,
  kPlanar = 4,
  kPanoramic = 5,
  kPlanarOrPanoramic = 6,
  kWatermark = 7,
  kMultiple = 8,
};

struct TwoViewGeometry {
  TwoViewConfig config = TwoViewConfig::kUndefined;
  FeatureMatches inlier_matches;
  // x2^T F x1 = 0 in pixels; zero when not estimated.
  Eigen::Matrix3d F = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d E = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  Rigid3 cam2_from_cam1;  // identity when not estimated
};

class Database {
 public:
  // Creates a new file with COLMAP 3.8's schema. Throws FileError when the
  // path already exists (use WriteDatabaseAtomically to replace one).
  static Database Create(const std::filesystem::path& path);
  // Opens an existing database and checks its schema. Throws FileError when
  // missing, FormatError naming the file when it is not a COLMAP 3.8
  // database (not SQLite, or missing tables or columns).
  static Database Open(const std::filesystem::path& path,
                       bool read_only = false);

  Database(Database&&) noexcept;
  Database& operator=(Database&&) noexcept;
  ~Database();

  const std::filesystem::path& path() const;

  // Groups many writes into one transaction (much faster).
  void BeginTransaction();
  void Commit();

  // Writes with the given id, or a new one when the id is invalid; returns
  // the id. Throws Error when the camera is invalid or the id is taken.
  camera_t WriteCamera(const Camera& camera);
  image_t WriteImage(const DatabaseImage& image);
  void WriteKeypoints(image_t image_id, const FeatureKeypoints& keypoints);
  void WriteDescriptors(image_t image_id,
                        const FeatureDescriptors& descriptors);
  // Matches from image_id1's keypoints to image_id2's; stored under the
  // ordered pair id (columns swapped when image_id1 > image_id2).
  void WriteMatches(image_t image_id1, image_t image_id2,
                    const FeatureMatches& matches);
  void WriteTwoViewGeometry(image_t image_id1, image_t image_id2,
                            const TwoViewGeometry& geometry);

  std::vector<Camera> ReadAllCameras() const;
  std::vector<DatabaseImage> ReadAllImages() const;
  // Empty when the image has none.
  FeatureKeypoints ReadKeypoints(image_t image_id) const;
  FeatureDescriptors ReadDescriptors(image_t image_id) const;
  // As seen from image_id1 to image_id2 (swapped back when needed).
  FeatureMatches ReadMatches(image_t image_id1, image_t image_id2) const;
  // config kUndefined and no matches when the pair has none.
  TwoViewGeometry ReadTwoViewGeometry(image_t image_id1,
                                      image_t image_id2) const;
  // Every pair id that has raw matches / a verified geometry.
  std::vector<image_pair_t> ReadMatchedPairIds() const;
  std::vector<image_pair_t> ReadTwoViewGeometryPairIds() const;

  size_t NumCameras() const;
  size_t NumImages() const;
  size_t NumKeypointImages() const;
  size_t NumMatchedPairs() const;
  size_t NumVerifiedPairs() const;

 private:
  explicit Database(std::unique_ptr<internal::SqliteConnection> connection);
  size_t CountRows(const std::string& table) const;

  std::unique_ptr<internal::SqliteConnection> connection_;
};

// Creates a fresh database at a temporary path beside `path`, calls
// fill(database), closes it and renames it onto `path`; on any error the
// temporary file is removed and `path` is left as it was.
void WriteDatabaseAtomically(const std::filesystem::path& path,
                             const std::function<void(Database&)>& fill);

}  // namespace ento3d
