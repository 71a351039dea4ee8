// The Middlebury, DTU and PLY converters, on small made-up files and on the
// real datasets in ../shared/datasets when present.
#include <zlib.h>

#include <cmath>
#include <fstream>
#include <random>
#include <sstream>

#include <gtest/gtest.h>

#include "colmap_bridge/dtu.h"
#include "colmap_bridge/middlebury.h"
#include "colmap_bridge/npz.h"
#include "colmap_bridge/projection_matrix.h"
#include "colmap_bridge/reconstruction_ply.h"
#include "colmap_bridge/test_support.h"
#include "core/error.h"
#include "core/ply_io.h"

namespace fs = std::filesystem;

namespace ento3d {
namespace {

using testing::FreshTempDir;
using testing::WriteBytes;

ProjectionMatrix ProjectionOf(const Reconstruction& model, image_t id) {
  const Image& image = model.image(id);
  return ComposeProjectionMatrix(
      model.camera(image.camera_id).CalibrationMatrix(), image.cam_from_world);
}

TEST(ProjectionMatrixTest, DecompositionRecoversKAndPoseAtAnyScaleAndSign) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    Eigen::Matrix3d K;
    K << 1500 + 100 * uniform(rng), 2 * uniform(rng), 320 + 50 * uniform(rng),
        0, 1400 + 100 * uniform(rng), 240 + 50 * uniform(rng), 0, 0, 1;
    const Rigid3 pose(
        Eigen::Quaterniond(uniform(rng), uniform(rng), uniform(rng),
                           uniform(rng)),
        Eigen::Vector3d(uniform(rng), uniform(rng), uniform(rng)));
    const double scale = (trial % 2 ? -1 : 1) * (0.01 + std::abs(uniform(rng)));
    const DecomposedProjection d =
        DecomposeProjectionMatrix(scale * ComposeProjectionMatrix(K, pose));
    EXPECT_LT((d.K - K).norm() / K.norm(), 1e-12);
    EXPECT_LT(RotationDistanceDeg(d.cam_from_world.rotation, pose.rotation),
              1e-9);
    EXPECT_LT((d.cam_from_world.translation - pose.translation).norm(), 1e-12);
  }
  EXPECT_THROW(DecomposeProjectionMatrix(ProjectionMatrix::Zero()), Error);
}

// Two views with a given size, written in Middlebury's format.
std::string SmallParFile(const std::string& second_name = "b.png") {
  return "2\n"
         "a.png 1000 0 320 0 1001 240 0 0 1 1 0 0 0 1 0 0 0 1 0.1 0.2 0.5\n" +
         second_name +
         " 1000 0 320 0 1001 240 0 0 1 0 -1 0 1 0 0 0 0 1 -0.1 0 0.6\n";
}

TEST(MiddleburyTest, ReadsPosesAndSharesTheCamera) {
  const fs::path dir = FreshTempDir("middlebury_small");
  WriteBytes(dir / "x_par.txt", SmallParFile());
  MiddleburyOptions options;
  options.width = 640;
  options.height = 480;
  options.scale = 1000;  // metres -> millimetres
  const Reconstruction model = ReadMiddleburyPar(dir / "x_par.txt", options);
  ASSERT_EQ(model.images().size(), 2u);
  EXPECT_EQ(model.cameras().size(), 1u);
  const Camera& camera = model.cameras().begin()->second;
  EXPECT_EQ(camera.model_id, CameraModelId::kPinhole);
  EXPECT_EQ(camera.params, std::vector<double>({1000, 1001, 320, 240}));
  EXPECT_EQ(model.image(1).cam_from_world.translation,
            Eigen::Vector3d(100, 200, 500));
  EXPECT_EQ(model.image(2).name, "b.png");
  options.share_identical_cameras = false;
  EXPECT_EQ(ReadMiddleburyPar(dir / "x_par.txt", options).cameras().size(), 2u);
}

TEST(MiddleburyTest, BadFilesAreFormatErrorsNamingTheLine) {
  const fs::path dir = FreshTempDir("middlebury_bad");
  MiddleburyOptions options;
  options.width = 640;
  options.height = 480;
  auto error_of = [&](const std::string& text) -> std::string {
    WriteBytes(dir / "bad_par.txt", text);
    try {
      ReadMiddleburyPar(dir / "bad_par.txt", options);
    } catch (const FormatError& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_NE(error_of(SmallParFile("../b.png")).find("bad_par.txt:3"),
            std::string::npos);
  EXPECT_NE(error_of("3\n" + SmallParFile().substr(2)).find("declares 3"),
            std::string::npos);
  EXPECT_NE(error_of("1\na.png 1 2 3\n").find("expected 22 fields"),
            std::string::npos);
  EXPECT_NE(error_of("1\na.png 1000 0 320 0 1001 240 0 0 1 2 0 0 0 1 0 0 0 1 "
                     "0 0 0\n")
                .find("not a rotation"),
            std::string::npos);
  EXPECT_NE(error_of("1\na.png 1000 5 320 0 1001 240 0 0 1 1 0 0 0 1 0 0 0 1 "
                     "0 0 0\n")
                .find("skew"),
            std::string::npos);
  options.width = 0;  // size from a.png, which does not exist
  options.height = 0;
  EXPECT_THROW(
      {
        WriteBytes(dir / "nosize_par.txt", SmallParFile());
        ReadMiddleburyPar(dir / "nosize_par.txt", options);
      },
      FileError);
}

TEST(MiddleburyDatasetTest, TempleRingReproducesTheGivenProjections) {
  const fs::path datasets = testing::DatasetsDir();
  if (datasets.empty()) {
    GTEST_SKIP() << "no datasets at " << ENTO3D_DATASETS_DIR
                 << "; skipping the templeRing check";
  }
  const fs::path par = datasets / "middlebury/templeRing/templeR_par.txt";
  const Reconstruction model = ReadMiddleburyPar(par);
  ASSERT_EQ(model.images().size(), 47u);
  EXPECT_EQ(model.cameras().size(), 1u);
  EXPECT_EQ(model.cameras().begin()->second.width, 640);
  EXPECT_EQ(model.cameras().begin()->second.height, 480);
  // The README's bounding box.
  const Eigen::Vector3d lo(-0.023121, -0.038009, -0.091940);
  const Eigen::Vector3d hi(0.078626, 0.121636, -0.017395);
  std::ifstream in(par);
  std::string line;
  std::getline(in, line);
  image_t id = 1;
  while (std::getline(in, line)) {
    std::istringstream fields(line);
    std::string name;
    fields >> name;
    if (name.empty()) continue;
    Eigen::Matrix<double, 3, 3, Eigen::RowMajor> K, R;
    Eigen::Vector3d t;
    for (int i = 0; i < 9; ++i) fields >> K.data()[i];
    for (int i = 0; i < 9; ++i) fields >> R.data()[i];
    fields >> t.x() >> t.y() >> t.z();
    ProjectionMatrix given;
    given << K * R, K * t;
    EXPECT_EQ(model.image(id).name, name);
    const ProjectionMatrix ours = ProjectionOf(model, id);
    EXPECT_LT((ours - given).norm() / given.norm(), 1e-9) << name;
    for (int corner = 0; corner < 8; ++corner) {
      const Eigen::Vector3d X(corner & 1 ? hi.x() : lo.x(),
                              corner & 2 ? hi.y() : lo.y(),
                              corner & 4 ? hi.z() : lo.z());
      const Eigen::Vector3d a = given * X.homogeneous();
      Eigen::Vector2d b;
      const Image& image = model.image(id);
      ASSERT_TRUE(
          model.camera(image.camera_id).Project(image.cam_from_world * X, &b));
      EXPECT_LT((a.hnormalized() - b).norm(), 1e-9) << name;
    }
    ++id;
  }
  EXPECT_EQ(id, 48u);
  // Millimetres: the same cameras, centres 1000 times further out.
  MiddleburyOptions mm;
  mm.scale = 1000;
  const Reconstruction scaled = ReadMiddleburyPar(par, mm);
  EXPECT_LT((scaled.image(5).ProjectionCentre() -
             1000 * model.image(5).ProjectionCentre())
                .norm(),
            1e-9);
}

// A minimal zip writer for tests: stored or deflated entries.
std::string MakeZip(
    const std::vector<std::pair<std::string, std::string>>& files,
    bool deflated) {
  std::string zip, directory;
  auto put16 = [](std::string* s, uint16_t v) {
    s->append(reinterpret_cast<char*>(&v), 2);
  };
  auto put32 = [](std::string* s, uint32_t v) {
    s->append(reinterpret_cast<char*>(&v), 4);
  };
  for (const auto& [name, content] : files) {
    std::string body = content;
    if (deflated) {
      z_stream z{};
      deflateInit2(&z, 9, Z_DEFLATED, -MAX_WBITS, 8, Z_DEFAULT_STRATEGY);
      body.assign(deflateBound(&z, content.size()), '\0');
      z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(content.data()));
      z.avail_in = content.size();
      z.next_out = reinterpret_cast<Bytef*>(body.data());
      z.avail_out = body.size();
      deflate(&z, Z_FINISH);
      body.resize(z.total_out);
      deflateEnd(&z);
    }
    const uint32_t crc = crc32(
        0, reinterpret_cast<const Bytef*>(content.data()), content.size());
    const uint32_t offset = zip.size();
    for (std::string* s : {&zip, &directory}) {
      put32(s, s == &zip ? 0x04034b50 : 0x02014b50);
      if (s == &directory) put16(s, 20);
      put16(s, 20);
      put16(s, 0);
      put16(s, deflated ? 8 : 0);
      put32(s, 0);
      put32(s, crc);
      put32(s, body.size());
      put32(s, content.size());
      put16(s, name.size());
      put16(s, 0);
      if (s == &directory) {
        put16(s, 0);
        put16(s, 0);
        put16(s, 0);
        put32(s, 0);
        put32(s, offset);
      }
      s->append(name);
    }
    zip += body;
  }
  const uint32_t directory_offset = zip.size();
  zip += directory;
  put32(&zip, 0x06054b50);
  put16(&zip, 0);
  put16(&zip, 0);
  put16(&zip, files.size());
  put16(&zip, files.size());
  put32(&zip, directory.size());
  put32(&zip, directory_offset);
  put16(&zip, 0);
  return zip;
}

std::string Npy(const Eigen::Matrix4d& m, bool float32) {
  std::string header = float32 ? "{'descr': '<f4', " : "{'descr': '<f8', ";
  header += "'fortran_order': False, 'shape': (4, 4), }";
  while ((10 + header.size() + 1) % 64 != 0) header += ' ';
  header += '\n';
  std::string out = "\x93NUMPY\x01";
  out += '\0';
  const uint16_t length = header.size();
  out.append(reinterpret_cast<const char*>(&length), 2);
  out += header;
  const Eigen::Matrix<double, 4, 4, Eigen::RowMajor> row_major = m;
  for (int i = 0; i < 16; ++i) {
    if (float32) {
      const float v = static_cast<float>(row_major.data()[i]);
      out.append(reinterpret_cast<const char*>(&v), 4);
    } else {
      out.append(reinterpret_cast<const char*>(&row_major.data()[i]), 8);
    }
  }
  return out;
}

TEST(NpzTest, ReadsStoredAndDeflatedEntries) {
  const fs::path dir = FreshTempDir("npz_entries");
  Eigen::Matrix4d m;
  m << 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 0, 0, 0, 1.0 / 3.0;
  for (const bool deflate : {false, true}) {
    const fs::path path = dir / (deflate ? "deflated.npz" : "stored.npz");
    WriteBytes(path, MakeZip({{"world_mat_0.npy", Npy(m, false)},
                              {"scale_mat_0.npy", Npy(m, true)}},
                             deflate));
    const auto arrays = ReadNpz(path);
    ASSERT_EQ(arrays.size(), 2u);
    EXPECT_EQ(arrays.at("world_mat_0").shape, std::vector<size_t>({4, 4}));
    EXPECT_EQ(arrays.at("world_mat_0").values[15], 1.0 / 3.0);
    EXPECT_EQ(arrays.at("world_mat_0").values[1], 2.0);
    EXPECT_EQ(arrays.at("scale_mat_0").values[15],
              static_cast<double>(static_cast<float>(1.0 / 3.0)));
    // Every truncation is an error, never a crash.
    const std::string bytes = testing::FileBytes(path);
    for (size_t length = 0; length < bytes.size(); length += 7) {
      WriteBytes(dir / "cut.npz", bytes.substr(0, length));
      EXPECT_THROW(ReadNpz(dir / "cut.npz"), FormatError) << length;
    }
  }
}

TEST(DtuTest, DecomposesWorldMatsOfAMadeUpFile) {
  const fs::path dir = FreshTempDir("dtu_small");
  Eigen::Matrix3d K;
  K << 2892.3, 0, 823.2, 0, 2883.2, 619.1, 0, 0, 1;
  const Rigid3 pose(Eigen::Quaterniond(0.9, 0.2, -0.3, 0.1),
                    Eigen::Vector3d(-20, 30, 600));
  Eigen::Matrix4d world = Eigen::Matrix4d::Identity();
  world.topRows<3>() = ComposeProjectionMatrix(K, pose);
  Eigen::Matrix4d scale = Eigen::Matrix4d::Identity() * 200;
  scale(3, 3) = 1;
  scale.block<3, 1>(0, 3) = Eigen::Vector3d(-10, 5, 600);
  WriteBytes(dir / "cameras_sphere.npz",
             MakeZip({{"world_mat_0.npy", Npy(world, false)},
                      {"scale_mat_0.npy", Npy(scale, false)}},
                     true));
  DtuOptions options;
  options.width = 1600;
  options.height = 1200;
  const Reconstruction model =
      ReadDtuCameras(dir / "cameras_sphere.npz", options);
  ASSERT_EQ(model.images().size(), 1u);
  EXPECT_EQ(model.image(1).name, "000000.png");
  EXPECT_LT((ProjectionOf(model, 1) - world.topRows<3>()).norm() / world.norm(),
            1e-12);
  options.unit_sphere = true;
  const Reconstruction unit =
      ReadDtuCameras(dir / "cameras_sphere.npz", options);
  const ProjectionMatrix expected = (world * scale).topRows<3>();
  const ProjectionMatrix got = ProjectionOf(unit, 1);
  EXPECT_LT((got / got(2, 3) - expected / expected(2, 3)).norm(), 1e-9);
}

TEST(DtuDatasetTest, Scan24CamerasReproduceTheWorldMats) {
  const fs::path datasets = testing::DatasetsDir();
  if (datasets.empty()) {
    GTEST_SKIP() << "no datasets at " << ENTO3D_DATASETS_DIR
                 << "; skipping the DTU scan24 check";
  }
  const fs::path npz = datasets / "dtu/scan24/cameras_sphere.npz";
  const Reconstruction model = ReadDtuCameras(npz);
  ASSERT_EQ(model.images().size(), 49u);
  EXPECT_EQ(model.image(1).name, "000000.png");
  EXPECT_EQ(model.image(49).name, "000048.png");
  const auto arrays = ReadNpz(npz);
  for (const auto& [id, image] : model.images()) {
    const Camera& camera = model.camera(image.camera_id);
    EXPECT_EQ(camera.width, 1600);
    EXPECT_EQ(camera.height, 1200);
    const std::vector<double>& v =
        arrays.at("world_mat_" + std::to_string(id - 1)).values;
    ProjectionMatrix given;
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 4; ++c) given(r, c) = v[4 * r + c];
    }
    ProjectionMatrix ours = ProjectionOf(model, id);
    ours *= given(2, 3) / ours(2, 3);
    // The float32 file's rounding skew is dropped; what remains is tiny.
    EXPECT_LT((ours - given).norm() / given.norm(), 1e-6) << image.name;
  }
  // DTU's cameras sit some 500-700 mm from the object, whose centre is
  // scale_mat's translation.
  const std::vector<double>& s = arrays.at("scale_mat_0").values;
  const Eigen::Vector3d centre(s[3], s[7], s[11]);
  const double distance = (model.image(1).ProjectionCentre() - centre).norm();
  EXPECT_GT(distance, 300) << centre.transpose();
  EXPECT_LT(distance, 1000);
  DtuOptions unit;
  unit.unit_sphere = true;
  const Reconstruction normalised = ReadDtuCameras(npz, unit);
  const double unit_distance = normalised.image(1).ProjectionCentre().norm();
  EXPECT_GT(unit_distance, 1.0);  // outside the unit sphere
  EXPECT_LT(unit_distance, 10.0);
}

TEST(ReconstructionPlyTest, WritesPointsAndCameraCentres) {
  const fs::path dir = FreshTempDir("reconstruction_ply");
  Reconstruction model;
  Camera camera = Camera::FromFocalLength(CameraModelId::kPinhole, 100, 64, 48);
  camera.camera_id = 1;
  model.AddCamera(camera);
  Image image;
  image.image_id = 1;
  image.name = "a.png";
  image.camera_id = 1;
  image.cam_from_world.translation = Eigen::Vector3d(0, 0, 10);
  model.AddImage(image);
  Point3D point;
  point.xyz = Eigen::Vector3d(1, 2, 3);
  point.color = Vector3ub(1, 2, 3);
  model.AddPoint3D(point);
  WriteReconstructionPly(dir / "model.ply", model);
  const PointCloud cloud = ReadPlyPointCloud(dir / "model.ply");
  ASSERT_EQ(cloud.size(), 2u);
  EXPECT_EQ(cloud.points[0], Eigen::Vector3f(1, 2, 3));
  EXPECT_EQ(cloud.points[1], Eigen::Vector3f(0, 0, -10));
  EXPECT_EQ(cloud.colors[1], Vector3ub(255, 0, 0));
  ReconstructionPlyOptions none;
  none.points = false;
  none.camera_centres = false;
  EXPECT_THROW(ReconstructionToPointCloud(model, none), OptionError);
}

}  // namespace
}  // namespace ento3d
