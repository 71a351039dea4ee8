#include "colmap_bridge/database.h"

#include <sqlite3.h>

#include <random>
#include <set>

#include <gtest/gtest.h>

#include "colmap_bridge/test_support.h"
#include "core/error.h"

namespace fs = std::filesystem;

namespace ento3d {
namespace {

using testing::FreshTempDir;

// name -> sql of every schema object, read with SQLite directly.
std::map<std::string, std::string> SchemaOf(const fs::path& path) {
  sqlite3* db = nullptr;
  EXPECT_EQ(sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr),
            SQLITE_OK);
  sqlite3_stmt* stmt = nullptr;
  sqlite3_prepare_v2(db,
                     "SELECT name, sql FROM sqlite_master WHERE sql NOT NULL",
                     -1, &stmt, nullptr);
  std::map<std::string, std::string> schema;
  while (sqlite3_step(stmt) == SQLITE_ROW) {
    schema[reinterpret_cast<const char*>(sqlite3_column_text(stmt, 0))] =
        reinterpret_cast<const char*>(sqlite3_column_text(stmt, 1));
  }
  sqlite3_finalize(stmt);
  sqlite3_close(db);
  return schema;
}

void RunSql(const fs::path& path, const std::string& sql) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(db, sql.c_str(), nullptr, nullptr, nullptr), SQLITE_OK)
      << sqlite3_errmsg(db);
  sqlite3_close(db);
}

Camera TestCamera(camera_t id) {
  Camera camera;
  camera.camera_id = id;
  camera.model_id = CameraModelId::kOpenCV;
  camera.width = 1600;
  camera.height = 1200;
  camera.params = {1234.5, 1236.25, 800.5, 599.75, -0.1, 0.01, 1e-4, -2e-4};
  camera.has_prior_focal_length = true;
  return camera;
}

TEST(PairIdTest, MatchesColmapFormula) {
  EXPECT_EQ(PairIdFromImagePair(1, 2), 2147483647ull * 1 + 2);
  EXPECT_EQ(PairIdFromImagePair(7, 3), 2147483647ull * 3 + 7);
  const auto pair = ImagePairFromPairId(PairIdFromImagePair(40, 12));
  EXPECT_EQ(pair.first, 12u);
  EXPECT_EQ(pair.second, 40u);
  EXPECT_THROW(PairIdFromImagePair(5, 5), Error);
}

TEST(DatabaseTest, RoundTripsEveryTable) {
  const fs::path dir = FreshTempDir("database_round_trip");
  const fs::path path = dir / "database.db";
  const Eigen::Quaterniond rotation =
      Eigen::Quaterniond(0.9, 0.1, -0.3, 0.2).normalized();
  const Eigen::Vector3d position(1.0 / 3.0, -150.25, 1e-9);
  FeatureKeypoints keypoints4;
  keypoints4.cols = 4;
  keypoints4.values = {1.5f, 2.5f, 3.0f, 0.25f, 10.f, 20.f, 1.f, -1.f};
  FeatureKeypoints keypoints6;
  keypoints6.cols = 6;
  keypoints6.values = {5.f, 6.f, 1.f, 0.f, 0.f, 1.f};
  FeatureDescriptors descriptors;
  for (int i = 0; i < 2 * kDescriptorDim; ++i) {
    descriptors.values.push_back(static_cast<uint8_t>(i * 7));
  }
  const FeatureMatches matches = {{0, 1}, {1, 0}, {5, 9}};
  TwoViewGeometry geometry;
  geometry.config = TwoViewConfig::kCalibrated;
  geometry.inlier_matches = {{0, 1}, {5, 9}};
  geometry.F << 0, -1e-6, 2e-3, 1e-6, 0, -3e-3, -2e-3, 3e-3, 1;
  geometry.E << 0, -1, 2, 1, 0, -3, -2, 3, 0;
  geometry.H << 1, 0.1, 5, 0, 1.2, 7, 0, 0.001, 1;
  geometry.cam2_from_cam1 = Rigid3(
      Eigen::Quaterniond(Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitY())),
      Eigen::Vector3d(1, 0, 0.1));
  {
    Database db = Database::Create(path);
    EXPECT_EQ(db.WriteCamera(TestCamera(3)), 3u);
    Camera fresh = TestCamera(kInvalidCameraId);
    fresh.model_id = CameraModelId::kSimpleRadial;
    fresh.params = {1000, 800, 600, 0.01};
    fresh.has_prior_focal_length = false;
    EXPECT_EQ(db.WriteCamera(fresh), 4u);
    DatabaseImage with_priors;
    with_priors.image_id = 2;
    with_priors.name = "sub/t0_p00.png";
    with_priors.camera_id = 3;
    with_priors.prior_rotation = rotation;
    with_priors.prior_position = position;
    EXPECT_EQ(db.WriteImage(with_priors), 2u);
    DatabaseImage without;
    without.name = "t0_p01.png";
    without.camera_id = 4;
    EXPECT_EQ(db.WriteImage(without), 3u);
    db.WriteKeypoints(2, keypoints4);
    db.WriteKeypoints(3, keypoints6);
    db.WriteDescriptors(2, descriptors);
    db.WriteMatches(3, 2, matches);  // stored swapped
    db.WriteTwoViewGeometry(3, 2, geometry);
    // A camera id that is taken, and an image whose camera does not exist.
    EXPECT_THROW(db.WriteCamera(TestCamera(3)), Error);
    DatabaseImage orphan;
    orphan.name = "orphan.png";
    orphan.camera_id = 99;
    EXPECT_THROW(db.WriteImage(orphan), Error);
  }
  const Database db = Database::Open(path, /*read_only=*/true);
  EXPECT_EQ(db.NumCameras(), 2u);
  EXPECT_EQ(db.NumImages(), 2u);
  const std::vector<Camera> cameras = db.ReadAllCameras();
  ASSERT_EQ(cameras.size(), 2u);
  EXPECT_EQ(cameras[0].params, TestCamera(3).params);
  EXPECT_EQ(cameras[0].model_id, CameraModelId::kOpenCV);
  EXPECT_TRUE(cameras[0].has_prior_focal_length);
  EXPECT_FALSE(cameras[1].has_prior_focal_length);
  const std::vector<DatabaseImage> images = db.ReadAllImages();
  ASSERT_EQ(images.size(), 2u);
  EXPECT_EQ(images[0].name, "sub/t0_p00.png");
  ASSERT_TRUE(images[0].prior_rotation && images[0].prior_position);
  EXPECT_EQ(images[0].prior_rotation->coeffs(), rotation.coeffs());
  EXPECT_EQ(*images[0].prior_position, position);
  EXPECT_FALSE(images[1].prior_rotation || images[1].prior_position);
  EXPECT_EQ(db.ReadKeypoints(2).values, keypoints4.values);
  EXPECT_EQ(db.ReadKeypoints(2).cols, 4);
  EXPECT_EQ(db.ReadKeypoints(3).cols, 6);
  EXPECT_EQ(db.ReadKeypoints(3).xy(0), Eigen::Vector2d(5, 6));
  EXPECT_EQ(db.ReadKeypoints(77).size(), 0u);
  EXPECT_EQ(db.ReadDescriptors(2).values, descriptors.values);
  EXPECT_EQ(db.ReadMatches(3, 2), matches);
  const FeatureMatches reversed = db.ReadMatches(2, 3);
  ASSERT_EQ(reversed.size(), matches.size());
  EXPECT_EQ(reversed[2].point2D_idx1, 9u);
  EXPECT_EQ(reversed[2].point2D_idx2, 5u);
  EXPECT_EQ(db.ReadMatchedPairIds(),
            std::vector<image_pair_t>{PairIdFromImagePair(2, 3)});

  const TwoViewGeometry same = db.ReadTwoViewGeometry(3, 2);
  EXPECT_EQ(same.config, TwoViewConfig::kCalibrated);
  EXPECT_EQ(same.inlier_matches, geometry.inlier_matches);
  EXPECT_TRUE(same.F.isApprox(geometry.F, 1e-15));
  EXPECT_TRUE(same.H.isApprox(geometry.H, 1e-12));
  EXPECT_TRUE(same.cam2_from_cam1.translation.isApprox(
      geometry.cam2_from_cam1.translation, 1e-12));
  const TwoViewGeometry other = db.ReadTwoViewGeometry(2, 3);
  EXPECT_EQ(other.F, geometry.F.transpose());
  EXPECT_EQ(other.inlier_matches[1].point2D_idx1, 9u);
  EXPECT_TRUE(
      (other.H * geometry.H).isApprox(Eigen::Matrix3d::Identity(), 1e-12));
}

TEST(DatabaseTest, StoresFundamentalMatrixRowMajorAsColmapDoes) {
  const fs::path path = FreshTempDir("database_row_major") / "database.db";
  {
    Database db = Database::Create(path);
    db.WriteCamera(TestCamera(1));
    DatabaseImage image;
    image.camera_id = 1;
    image.name = "a.png";
    db.WriteImage(image);
    image.name = "b.png";
    db.WriteImage(image);
    TwoViewGeometry g;
    g.F << 1, 2, 3, 4, 5, 6, 7, 8, 9;
    db.WriteTwoViewGeometry(1, 2, g);
  }
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  sqlite3_stmt* stmt = nullptr;
  sqlite3_prepare_v2(db, "SELECT F FROM two_view_geometries", -1, &stmt,
                     nullptr);
  ASSERT_EQ(sqlite3_step(stmt), SQLITE_ROW);
  ASSERT_EQ(sqlite3_column_bytes(stmt, 0), 72);
  const double* f = static_cast<const double*>(sqlite3_column_blob(stmt, 0));
  EXPECT_EQ(f[1], 2.0);  // row-major: F(0, 1) second
  EXPECT_EQ(f[3], 4.0);
  sqlite3_finalize(stmt);
  sqlite3_close(db);
}

TEST(DatabaseTest, CreateRefusesAnExistingFile) {
  const fs::path path = FreshTempDir("database_exists") / "database.db";
  testing::WriteBytes(path, "keep me");
  EXPECT_THROW(Database::Create(path), FileError);
  EXPECT_EQ(testing::FileBytes(path), "keep me");
}

TEST(DatabaseTest, RejectsAFileThatIsNotSqlite) {
  const fs::path path = FreshTempDir("database_not_sqlite") / "database.db";
  testing::WriteBytes(path, std::string(4096, 'x'));
  try {
    Database::Open(path);
    FAIL() << "opened a non-database";
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(Database::Open(path.parent_path() / "missing.db"), FileError);
}

TEST(DatabaseTest, RejectsAnotherProgramsSqliteFile) {
  const fs::path path = FreshTempDir("database_foreign") / "other.db";
  RunSql(path, "CREATE TABLE photos(id INTEGER, path TEXT);");
  try {
    Database::Open(path);
    FAIL() << "opened a foreign database";
  } catch (const FormatError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(path.string()), std::string::npos) << what;
    EXPECT_NE(what.find("table 'cameras' is missing"), std::string::npos)
        << what;
  }
}

TEST(DatabaseTest, RejectsANewerColmapSchemaWithoutPriorColumns) {
  const fs::path path = FreshTempDir("database_newer") / "database.db";
  { Database::Create(path); }
  // COLMAP 3.9+ moved the priors out of the images table.
  RunSql(path,
         "DROP TABLE images; CREATE TABLE images (image_id INTEGER PRIMARY "
         "KEY, name TEXT, camera_id INTEGER);");
  try {
    Database::Open(path);
    FAIL() << "opened a database without prior columns";
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("no column 'prior_qw'"),
              std::string::npos)
        << e.what();
  }
}

TEST(DatabaseTest, AtomicWriteKeepsTheOldFileOnFailure) {
  const fs::path dir = FreshTempDir("database_atomic");
  const fs::path path = dir / "database.db";
  WriteDatabaseAtomically(path,
                          [](Database& db) { db.WriteCamera(TestCamera(1)); });
  const std::string before = testing::FileBytes(path);
  EXPECT_THROW(WriteDatabaseAtomically(path,
                                       [](Database& db) {
                                         db.WriteCamera(TestCamera(2));
                                         throw Error("interrupted");
                                       }),
               Error);
  EXPECT_EQ(testing::FileBytes(path), before);
  EXPECT_EQ(testing::CountFiles(dir), 1u);  // no temporary or journal left
  EXPECT_EQ(Database::Open(path).ReadAllCameras().at(0).camera_id, 1u);
}

TEST(DatabaseColmapTest, SchemaIsIdenticalToColmapDatabaseCreator) {
  ENTO3D_SKIP_WITHOUT_COLMAP();
  const fs::path dir = FreshTempDir("database_schema_colmap");
  testing::RunColmap("database_creator",
                     {"--database_path", (dir / "colmap.db").string()}, dir);
  { Database::Create(dir / "ours.db"); }
  const auto theirs = SchemaOf(dir / "colmap.db");
  const auto ours = SchemaOf(dir / "ours.db");
  ASSERT_FALSE(theirs.empty());
  EXPECT_EQ(ours, theirs);
  // And we open colmap's own file.
  EXPECT_EQ(Database::Open(dir / "colmap.db").NumImages(), 0u);
}

// Two views of random points, with unique sparse descriptors per point:
// colmap's exhaustive matcher must read our keypoints and descriptors, match
// them and verify the pair; its F must satisfy the epipolar constraint on
// our points when read back (which checks its layout and the pair id).
TEST(DatabaseColmapTest, ColmapMatchesAndVerifiesOurFeatures) {
  ENTO3D_SKIP_WITHOUT_COLMAP();
  const fs::path dir = FreshTempDir("database_colmap_match");
  const fs::path path = dir / "database.db";
  Camera camera =
      Camera::FromFocalLength(CameraModelId::kPinhole, 600, 640, 480);
  camera.camera_id = 1;
  camera.has_prior_focal_length = true;
  const Rigid3 cam1_from_world;
  const Rigid3 cam2_from_world(
      Eigen::Quaterniond(Eigen::AngleAxisd(0.15, Eigen::Vector3d::UnitY())),
      Eigen::Vector3d(-0.8, 0.1, 0.05));
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  std::uniform_int_distribution<int> slot(0, kDescriptorDim - 1);
  FeatureKeypoints kp1, kp2;
  FeatureDescriptors d1, d2;
  std::vector<Eigen::Vector2d> x1, x2;
  const int kNumPoints = 200;
  for (int i = 0; i < kNumPoints; ++i) {
    const Eigen::Vector3d point(1.5 * uniform(rng), 1.0 * uniform(rng),
                                6.0 + 2.0 * uniform(rng));
    Eigen::Vector2d a, b;
    if (!camera.Project(cam1_from_world * point, &a) ||
        !camera.Project(cam2_from_world * point, &b)) {
      continue;
    }
    if (a.x() < 0 || a.x() > 640 || a.y() < 0 || a.y() > 480 || b.x() < 0 ||
        b.x() > 640 || b.y() < 0 || b.y() > 480) {
      continue;
    }
    std::vector<uint8_t> descriptor(kDescriptorDim, 0);
    for (int k = 0; k < 8; ++k) descriptor[slot(rng)] = 181;  // |d| ~ 512
    x1.push_back(a);
    x2.push_back(b);
    auto add_keypoint = [](FeatureKeypoints* kp, const Eigen::Vector2d& x) {
      const float row[6] = {static_cast<float>(x.x()),
                            static_cast<float>(x.y()),
                            2.f,
                            0.f,
                            0.f,
                            2.f};
      kp->values.insert(kp->values.end(), row, row + 6);
    };
    add_keypoint(&kp1, a);
    add_keypoint(&kp2, b);
    d1.values.insert(d1.values.end(), descriptor.begin(), descriptor.end());
    d2.values.insert(d2.values.end(), descriptor.begin(), descriptor.end());
  }
  ASSERT_GT(x1.size(), 100u);
  {
    Database db = Database::Create(path);
    db.WriteCamera(camera);
    for (const std::string name : {"a.png", "b.png"}) {
      DatabaseImage image;
      image.name = name;
      image.camera_id = 1;
      db.WriteImage(image);
    }
    db.WriteKeypoints(1, kp1);
    db.WriteKeypoints(2, kp2);
    db.WriteDescriptors(1, d1);
    db.WriteDescriptors(2, d2);
  }
  testing::RunColmap(
      "exhaustive_matcher",
      {"--database_path", path.string(), "--SiftMatching.use_gpu", "0"}, dir);
  const Database db = Database::Open(path);
  EXPECT_EQ(db.NumMatchedPairs(), 1u);
  const FeatureMatches matches = db.ReadMatches(1, 2);
  EXPECT_GT(matches.size(), x1.size() * 9 / 10);
  for (const FeatureMatch& m : matches)
    EXPECT_EQ(m.point2D_idx1, m.point2D_idx2);
  const TwoViewGeometry geometry = db.ReadTwoViewGeometry(1, 2);
  EXPECT_EQ(geometry.config, TwoViewConfig::kCalibrated);
  ASSERT_GT(geometry.inlier_matches.size(), x1.size() * 9 / 10);
  double worst = 0;
  for (const FeatureMatch& m : geometry.inlier_matches) {
    const Eigen::Vector3d a = x1[m.point2D_idx1].homogeneous();
    const Eigen::Vector3d b = x2[m.point2D_idx2].homogeneous();
    const Eigen::Vector3d line = geometry.F * a;
    worst = std::max(worst, std::abs(b.dot(line)) / line.head<2>().norm());
  }
  EXPECT_LT(worst, 0.5) << "epipolar distance in pixels";
}

}  // namespace
}  // namespace ento3d
