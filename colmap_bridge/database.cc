#include "colmap_bridge/database.h"

#include <cmath>
#include <cstring>
#include <map>
#include <set>

#include "colmap_bridge/database_schema.h"
#include "colmap_bridge/sqlite_util.h"
#include "core/atomic_file.h"
#include "core/error.h"

namespace fs = std::filesystem;

namespace ento3d {
namespace {

using internal::SqliteConnection;
using internal::SqliteStatement;

template <typename T>
std::vector<T> BlobToVector(const std::string& blob) {
  std::vector<T> values(blob.size() / sizeof(T));
  if (!values.empty()) std::memcpy(values.data(), blob.data(), blob.size());
  return values;
}

// Reads a rows x cols blob of T from columns (col, col+1, col+2) and checks
// that its size agrees with the declared shape.
template <typename T>
std::vector<T> ReadMatrixBlob(const SqliteStatement& stmt, int col,
                              const std::string& what, int64_t* rows_out,
                              int64_t* cols_out, const fs::path& path) {
  const int64_t rows = stmt.ColumnInt64(col);
  const int64_t cols = stmt.ColumnInt64(col + 1);
  const std::string blob = stmt.ColumnBlob(col + 2);
  Require<FormatError>(rows >= 0 && cols >= 0 &&
                           static_cast<uint64_t>(rows) *
                                   static_cast<uint64_t>(cols) * sizeof(T) ==
                               blob.size(),
                       path.string(), ": ", what, " declares ", rows, " x ",
                       cols, " values of ", sizeof(T),
                       " bytes but its blob holds ", blob.size(), " bytes");
  *rows_out = rows;
  *cols_out = cols;
  return BlobToVector<T>(blob);
}

FeatureMatches MatchesFromValues(const std::vector<uint32_t>& values,
                                 bool swap) {
  FeatureMatches matches(values.size() / 2);
  for (size_t i = 0; i < matches.size(); ++i) {
    matches[i].point2D_idx1 = values[2 * i + (swap ? 1 : 0)];
    matches[i].point2D_idx2 = values[2 * i + (swap ? 0 : 1)];
  }
  return matches;
}

std::vector<uint32_t> ValuesFromMatches(const FeatureMatches& matches,
                                        bool swap) {
  std::vector<uint32_t> values(2 * matches.size());
  for (size_t i = 0; i < matches.size(); ++i) {
    values[2 * i + (swap ? 1 : 0)] = matches[i].point2D_idx1;
    values[2 * i + (swap ? 0 : 1)] = matches[i].point2D_idx2;
  }
  return values;
}

// COLMAP stores F, E and H row-major (it transposes its column-major Eigen
// matrices before writing).
std::string MatrixToBlob(const Eigen::Matrix3d& m) {
  const Eigen::Matrix<double, 3, 3, Eigen::RowMajor> row_major = m;
  return std::string(reinterpret_cast<const char*>(row_major.data()),
                     9 * sizeof(double));
}

Eigen::Matrix3d MatrixFromBlob(const std::string& blob, const char* what,
                               const fs::path& path) {
  if (blob.empty()) return Eigen::Matrix3d::Zero();
  Require<FormatError>(blob.size() == 9 * sizeof(double), path.string(),
                       ": two-view geometry ", what, " holds ", blob.size(),
                       " bytes, expected 72 (3x3 float64)");
  Eigen::Matrix<double, 3, 3, Eigen::RowMajor> m;
  std::memcpy(m.data(), blob.data(), blob.size());
  return m;
}

bool SwapPair(image_t image_id1, image_t image_id2) {
  return image_id1 > image_id2;
}

// The geometry as seen from the other image.
TwoViewGeometry Inverted(const TwoViewGeometry& g) {
  TwoViewGeometry inverse = g;
  inverse.F = g.F.transpose();
  inverse.E = g.E.transpose();
  inverse.H = g.H.isZero() ? g.H : Eigen::Matrix3d(g.H.inverse());
  inverse.cam2_from_cam1 = g.cam2_from_cam1.Inverse();
  for (FeatureMatch& m : inverse.inlier_matches)
    std::swap(m.point2D_idx1, m.point2D_idx2);
  return inverse;
}

}  // namespace

image_pair_t PairIdFromImagePair(image_t image_id1, image_t image_id2) {
  Require(image_id1 != image_id2, "an image pair needs two different images (",
          image_id1, ")");
  if (SwapPair(image_id1, image_id2)) std::swap(image_id1, image_id2);
  return kColmapMaxNumImages * image_id1 + image_id2;
}

std::pair<image_t, image_t> ImagePairFromPairId(image_pair_t pair_id) {
  return {static_cast<image_t>(pair_id / kColmapMaxNumImages),
          static_cast<image_t>(pair_id % kColmapMaxNumImages)};
}

Database::Database(std::unique_ptr<internal::SqliteConnection> connection)
    : connection_(std::move(connection)) {}
Database::Database(Database&&) noexcept = default;
Database& Database::operator=(Database&&) noexcept = default;
Database::~Database() = default;

Database Database::Create(const fs::path& path) {
  std::error_code ec;
  Require<FileError>(!fs::exists(path, ec), path.string(),
                     ": already exists; not overwriting a database");
  auto connection = std::make_unique<SqliteConnection>(path, true, false);
  connection->Execute("PRAGMA foreign_keys=ON");
  connection->Execute("BEGIN");
  internal::CreateColmapSchema(*connection);
  connection->Execute("COMMIT");
  return Database(std::move(connection));
}

Database Database::Open(const fs::path& path, bool read_only) {
  std::error_code ec;
  Require<FileError>(fs::is_regular_file(path, ec), path.string(),
                     ": no such database file");
  auto connection = std::make_unique<SqliteConnection>(path, false, read_only);
  // SQLite opens lazily: a file that is not a database fails here.
  try {
    internal::CheckColmapSchema(*connection);
  } catch (const FormatError& e) {
    const std::string what = e.what();
    if (what.find("not a COLMAP") != std::string::npos) throw;
    throw FormatError(StrCat(path.string(),
                             ": not an SQLite database, so not a COLMAP "
                             "database (",
                             what, ")"));
  }
  if (!read_only) connection->Execute("PRAGMA foreign_keys=ON");
  return Database(std::move(connection));
}

const fs::path& Database::path() const { return connection_->path(); }

void Database::BeginTransaction() { connection_->Execute("BEGIN"); }
void Database::Commit() { connection_->Execute("COMMIT"); }

camera_t Database::WriteCamera(const Camera& camera) {
  camera.CheckOrThrow(StrCat(path().string(), ": camera ", camera.camera_id));
  SqliteStatement stmt(*connection_,
                       "INSERT INTO cameras(camera_id, model, width, height, "
                       "params, prior_focal_length) VALUES(?, ?, ?, ?, ?, ?)");
  if (camera.camera_id == kInvalidCameraId) {
    stmt.BindNull(1);
  } else {
    stmt.BindInt64(1, camera.camera_id);
  }
  stmt.BindInt64(2, static_cast<int>(camera.model_id));
  stmt.BindInt64(3, camera.width);
  stmt.BindInt64(4, camera.height);
  stmt.BindBlob(5, camera.params.data(), camera.params.size() * sizeof(double));
  stmt.BindInt64(6, camera.has_prior_focal_length ? 1 : 0);
  stmt.Run();
  return static_cast<camera_t>(connection_->LastInsertRowId());
}

image_t Database::WriteImage(const DatabaseImage& image) {
  Require(!image.name.empty(), path().string(), ": image ", image.image_id,
          " has an empty name");
  SqliteStatement stmt(*connection_,
                       "INSERT INTO images(image_id, name, camera_id, "
                       "prior_qw, prior_qx, prior_qy, prior_qz, prior_tx, "
                       "prior_ty, prior_tz) VALUES(?, ?, ?, ?, ?, ?, ?, ?, ?, "
                       "?)");
  if (image.image_id == kInvalidImageId) {
    stmt.BindNull(1);
  } else {
    Require(image.image_id < kColmapMaxNumImages, path().string(), ": image ",
            image.name, " has id ", image.image_id,
            ", above COLMAP's limit of ", kColmapMaxNumImages - 1);
    stmt.BindInt64(1, image.image_id);
  }
  stmt.BindText(2, image.name);
  stmt.BindInt64(3, image.camera_id);
  for (int i = 0; i < 4; ++i) stmt.BindNull(4 + i);
  for (int i = 0; i < 3; ++i) stmt.BindNull(8 + i);
  if (image.prior_rotation) {
    const Eigen::Quaterniond& q = *image.prior_rotation;
    stmt.BindDouble(4, q.w());
    stmt.BindDouble(5, q.x());
    stmt.BindDouble(6, q.y());
    stmt.BindDouble(7, q.z());
  }
  if (image.prior_position) {
    for (int i = 0; i < 3; ++i)
      stmt.BindDouble(8 + i, (*image.prior_position)[i]);
  }
  stmt.Run();
  return static_cast<image_t>(connection_->LastInsertRowId());
}

void Database::WriteKeypoints(image_t image_id,
                              const FeatureKeypoints& keypoints) {
  Require(keypoints.cols == 2 || keypoints.cols == 4 || keypoints.cols == 6,
          path().string(), ": keypoints of image ", image_id, " have ",
          keypoints.cols, " columns; COLMAP stores 2, 4 or 6");
  Require(keypoints.values.size() % keypoints.cols == 0, path().string(),
          ": keypoints of image ", image_id, ": ", keypoints.values.size(),
          " values are not a multiple of ", keypoints.cols, " columns");
  SqliteStatement stmt(*connection_,
                       "INSERT OR REPLACE INTO keypoints(image_id, rows, "
                       "cols, data) VALUES(?, ?, ?, ?)");
  stmt.BindInt64(1, image_id);
  stmt.BindInt64(2, static_cast<int64_t>(keypoints.size()));
  stmt.BindInt64(3, keypoints.cols);
  stmt.BindBlob(4, keypoints.values.data(),
                keypoints.values.size() * sizeof(float));
  stmt.Run();
}

void Database::WriteDescriptors(image_t image_id,
                                const FeatureDescriptors& descriptors) {
  Require(descriptors.values.size() % kDescriptorDim == 0, path().string(),
          ": descriptors of image ", image_id, ": ", descriptors.values.size(),
          " values are not a multiple of 128");
  SqliteStatement stmt(*connection_,
                       "INSERT OR REPLACE INTO descriptors(image_id, rows, "
                       "cols, data) VALUES(?, ?, ?, ?)");
  stmt.BindInt64(1, image_id);
  stmt.BindInt64(2, static_cast<int64_t>(descriptors.size()));
  stmt.BindInt64(3, kDescriptorDim);
  stmt.BindBlob(4, descriptors.values.data(), descriptors.values.size());
  stmt.Run();
}

void Database::WriteMatches(image_t image_id1, image_t image_id2,
                            const FeatureMatches& matches) {
  const std::vector<uint32_t> values =
      ValuesFromMatches(matches, SwapPair(image_id1, image_id2));
  SqliteStatement stmt(*connection_,
                       "INSERT OR REPLACE INTO matches(pair_id, rows, cols, "
                       "data) VALUES(?, ?, ?, ?)");
  stmt.BindInt64(
      1, static_cast<int64_t>(PairIdFromImagePair(image_id1, image_id2)));
  stmt.BindInt64(2, static_cast<int64_t>(matches.size()));
  stmt.BindInt64(3, 2);
  stmt.BindBlob(4, values.data(), values.size() * sizeof(uint32_t));
  stmt.Run();
}

void Database::WriteTwoViewGeometry(image_t image_id1, image_t image_id2,
                                    const TwoViewGeometry& geometry) {
  const TwoViewGeometry stored =
      SwapPair(image_id1, image_id2) ? Inverted(geometry) : geometry;
  const std::vector<uint32_t> values =
      ValuesFromMatches(stored.inlier_matches, false);
  SqliteStatement stmt(*connection_,
                       "INSERT OR REPLACE INTO two_view_geometries(pair_id, "
                       "rows, cols, data, config, F, E, H, qvec, tvec) "
                       "VALUES(?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
  stmt.BindInt64(
      1, static_cast<int64_t>(PairIdFromImagePair(image_id1, image_id2)));
  stmt.BindInt64(2, static_cast<int64_t>(stored.inlier_matches.size()));
  stmt.BindInt64(3, 2);
  stmt.BindBlob(4, values.data(), values.size() * sizeof(uint32_t));
  stmt.BindInt64(5, static_cast<int>(stored.config));
  const std::string f = MatrixToBlob(stored.F), e = MatrixToBlob(stored.E),
                    h = MatrixToBlob(stored.H);
  stmt.BindBlob(6, f.data(), f.size());
  stmt.BindBlob(7, e.data(), e.size());
  stmt.BindBlob(8, h.data(), h.size());
  const Eigen::Quaterniond& q = stored.cam2_from_cam1.rotation;
  const double qvec[4] = {q.w(), q.x(), q.y(), q.z()};
  stmt.BindBlob(9, qvec, sizeof(qvec));
  stmt.BindBlob(10, stored.cam2_from_cam1.translation.data(),
                3 * sizeof(double));
  stmt.Run();
}

std::vector<Camera> Database::ReadAllCameras() const {
  std::vector<Camera> cameras;
  SqliteStatement stmt(*connection_,
                       "SELECT camera_id, model, width, height, params, "
                       "prior_focal_length FROM cameras ORDER BY camera_id");
  while (stmt.Step()) {
    Camera camera;
    camera.camera_id = static_cast<camera_t>(stmt.ColumnInt64(0));
    const int64_t model = stmt.ColumnInt64(1);
    camera.model_id = static_cast<CameraModelId>(model);
    Require<FormatError>(
        CameraModelNumParams(camera.model_id) > 0, path().string(), ": camera ",
        camera.camera_id, " has unknown model id ", model,
        " (supported: ", SupportedCameraModelNames().size(), " models, ids 0-",
        SupportedCameraModelNames().size() - 1, ")");
    camera.width = static_cast<int>(stmt.ColumnInt64(2));
    camera.height = static_cast<int>(stmt.ColumnInt64(3));
    const std::string blob = stmt.ColumnBlob(4);
    Require<FormatError>(
        blob.size() == CameraModelNumParams(camera.model_id) * sizeof(double),
        path().string(), ": camera ", camera.camera_id, " (",
        camera.ModelName(), ") has a ", blob.size(),
        "-byte params blob; the model needs ",
        CameraModelNumParams(camera.model_id), " float64 values");
    camera.params = BlobToVector<double>(blob);
    camera.has_prior_focal_length = stmt.ColumnInt64(5) != 0;
    cameras.push_back(camera);
  }
  return cameras;
}

std::vector<DatabaseImage> Database::ReadAllImages() const {
  std::vector<DatabaseImage> images;
  SqliteStatement stmt(*connection_,
                       "SELECT image_id, name, camera_id, prior_qw, prior_qx, "
                       "prior_qy, prior_qz, prior_tx, prior_ty, prior_tz FROM "
                       "images ORDER BY image_id");
  while (stmt.Step()) {
    DatabaseImage image;
    image.image_id = static_cast<image_t>(stmt.ColumnInt64(0));
    image.name = stmt.ColumnText(1);
    image.camera_id = static_cast<camera_t>(stmt.ColumnInt64(2));
    bool has_q = true, has_t = true;
    for (int i = 3; i < 7; ++i) has_q = has_q && !stmt.IsNull(i);
    for (int i = 7; i < 10; ++i) has_t = has_t && !stmt.IsNull(i);
    if (has_q) {
      image.prior_rotation =
          Eigen::Quaterniond(stmt.ColumnDouble(3), stmt.ColumnDouble(4),
                             stmt.ColumnDouble(5), stmt.ColumnDouble(6));
    }
    if (has_t) {
      image.prior_position = Eigen::Vector3d(
          stmt.ColumnDouble(7), stmt.ColumnDouble(8), stmt.ColumnDouble(9));
    }
    images.push_back(image);
  }
  return images;
}

FeatureKeypoints Database::ReadKeypoints(image_t image_id) const {
  SqliteStatement stmt(
      *connection_,
      "SELECT rows, cols, data FROM keypoints WHERE image_id = ?");
  stmt.BindInt64(1, image_id);
  FeatureKeypoints keypoints;
  if (!stmt.Step()) {
    keypoints.cols = 2;
    return keypoints;
  }
  int64_t rows = 0, cols = 0;
  keypoints.values = ReadMatrixBlob<float>(
      stmt, 0, StrCat("keypoints of image ", image_id), &rows, &cols, path());
  Require<FormatError>(cols == 2 || cols == 4 || cols == 6 || rows == 0,
                       path().string(), ": keypoints of image ", image_id,
                       " have ", cols, " columns; COLMAP uses 2, 4 or 6");
  keypoints.cols = rows == 0 && cols == 0 ? 2 : static_cast<int>(cols);
  return keypoints;
}

FeatureDescriptors Database::ReadDescriptors(image_t image_id) const {
  SqliteStatement stmt(
      *connection_,
      "SELECT rows, cols, data FROM descriptors WHERE image_id = ?");
  stmt.BindInt64(1, image_id);
  FeatureDescriptors descriptors;
  if (!stmt.Step()) return descriptors;
  int64_t rows = 0, cols = 0;
  descriptors.values = ReadMatrixBlob<uint8_t>(
      stmt, 0, StrCat("descriptors of image ", image_id), &rows, &cols, path());
  Require<FormatError>(cols == kDescriptorDim || rows == 0, path().string(),
                       ": descriptors of image ", image_id, " have ", cols,
                       " columns; COLMAP's SIFT descriptors have 128");
  return descriptors;
}

FeatureMatches Database::ReadMatches(image_t image_id1,
                                     image_t image_id2) const {
  SqliteStatement stmt(
      *connection_, "SELECT rows, cols, data FROM matches WHERE pair_id = ?");
  stmt.BindInt64(
      1, static_cast<int64_t>(PairIdFromImagePair(image_id1, image_id2)));
  if (!stmt.Step()) return {};
  int64_t rows = 0, cols = 0;
  const std::vector<uint32_t> values = ReadMatrixBlob<uint32_t>(
      stmt, 0, StrCat("matches of images ", image_id1, "-", image_id2), &rows,
      &cols, path());
  Require<FormatError>(cols == 2 || rows == 0, path().string(),
                       ": matches of images ", image_id1, "-", image_id2,
                       " have ", cols, " columns, expected 2");
  return MatchesFromValues(values, SwapPair(image_id1, image_id2));
}

TwoViewGeometry Database::ReadTwoViewGeometry(image_t image_id1,
                                              image_t image_id2) const {
  SqliteStatement stmt(*connection_,
                       "SELECT rows, cols, data, config, F, E, H, qvec, tvec "
                       "FROM two_view_geometries WHERE pair_id = ?");
  stmt.BindInt64(
      1, static_cast<int64_t>(PairIdFromImagePair(image_id1, image_id2)));
  TwoViewGeometry geometry;
  if (!stmt.Step()) return geometry;
  const std::string what =
      StrCat("two-view geometry of images ", image_id1, "-", image_id2);
  int64_t rows = 0, cols = 0;
  const std::vector<uint32_t> values =
      ReadMatrixBlob<uint32_t>(stmt, 0, what, &rows, &cols, path());
  Require<FormatError>(cols == 2 || rows == 0, path().string(), ": ", what,
                       " has ", cols, " columns, expected 2");
  geometry.inlier_matches = MatchesFromValues(values, false);
  geometry.config = static_cast<TwoViewConfig>(stmt.ColumnInt64(3));
  geometry.F = MatrixFromBlob(stmt.ColumnBlob(4), "F", path());
  geometry.E = MatrixFromBlob(stmt.ColumnBlob(5), "E", path());
  geometry.H = MatrixFromBlob(stmt.ColumnBlob(6), "H", path());
  const std::string qvec = stmt.ColumnBlob(7), tvec = stmt.ColumnBlob(8);
  if (qvec.size() == 4 * sizeof(double) && tvec.size() == 3 * sizeof(double)) {
    double q[4];
    std::memcpy(q, qvec.data(), sizeof(q));
    geometry.cam2_from_cam1.rotation =
        Eigen::Quaterniond(q[0], q[1], q[2], q[3]);
    std::memcpy(geometry.cam2_from_cam1.translation.data(), tvec.data(),
                tvec.size());
  } else {
    Require<FormatError>(qvec.empty() && tvec.empty(), path().string(), ": ",
                         what, " has a ", qvec.size(), "-byte qvec and a ",
                         tvec.size(), "-byte tvec, expected 32 and 24");
  }
  return SwapPair(image_id1, image_id2) ? Inverted(geometry) : geometry;
}

std::vector<image_pair_t> Database::ReadMatchedPairIds() const {
  std::vector<image_pair_t> ids;
  SqliteStatement stmt(*connection_,
                       "SELECT pair_id FROM matches ORDER BY pair_id");
  while (stmt.Step())
    ids.push_back(static_cast<image_pair_t>(stmt.ColumnInt64(0)));
  return ids;
}

std::vector<image_pair_t> Database::ReadTwoViewGeometryPairIds() const {
  std::vector<image_pair_t> ids;
  SqliteStatement stmt(
      *connection_, "SELECT pair_id FROM two_view_geometries ORDER BY pair_id");
  while (stmt.Step())
    ids.push_back(static_cast<image_pair_t>(stmt.ColumnInt64(0)));
  return ids;
}

size_t Database::CountRows(const std::string& table) const {
  SqliteStatement stmt(*connection_, "SELECT COUNT(*) FROM " + table);
  stmt.Step();
  return static_cast<size_t>(stmt.ColumnInt64(0));
}

size_t Database::NumCameras() const { return CountRows("cameras"); }
size_t Database::NumImages() const { return CountRows("images"); }
size_t Database::NumKeypointImages() const { return CountRows("keypoints"); }
size_t Database::NumMatchedPairs() const { return CountRows("matches"); }
size_t Database::NumVerifiedPairs() const {
  return CountRows("two_view_geometries");
}

void WriteDatabaseAtomically(const fs::path& path,
                             const std::function<void(Database&)>& fill) {
  WriteAtomically(path, [&](const fs::path& temporary) {
    // The journal of the temporary file is removed again when it closes.
    try {
      Database database = Database::Create(temporary);
      database.BeginTransaction();
      fill(database);
      database.Commit();
    } catch (...) {
      std::error_code ec;
      fs::remove(fs::path(temporary.string() + "-journal"), ec);
      throw;
    }
  });
}

}  // namespace ento3d
