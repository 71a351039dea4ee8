#include "colmap_bridge/model_io.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "colmap_bridge/test_support.h"
#include "core/error.h"

namespace fs = std::filesystem;

namespace ento3d {
namespace {

using testing::FileBytes;
using testing::FreshTempDir;
using testing::WriteBytes;

// Two cameras, three images (one without points), points with tracks, and
// values that need all 17 digits.
Reconstruction MakeModel() {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  Reconstruction model;
  Camera a;
  a.camera_id = 1;
  a.model_id = CameraModelId::kSimpleRadial;
  a.width = 2736;
  a.height = 1824;
  a.params = {7907.5425790754256, 1368.1 + 1.0 / 3.0, 912.0, -0.0123};
  model.AddCamera(a);
  Camera b;
  b.camera_id = 7;
  b.model_id = CameraModelId::kOpenCV;
  b.width = 640;
  b.height = 480;
  b.params = {500.1, 501.2, 320.3, 240.4, 1e-3, -2e-4, 3e-5, -4e-6};
  model.AddCamera(b);
  for (image_t id : {2u, 5u, 9u}) {
    Image image;
    image.image_id = id;
    image.name =
        id == 5 ? "sub/t1_p05.png" : "t0_p0" + std::to_string(id) + ".png";
    image.camera_id = id == 9 ? 7 : 1;
    image.cam_from_world.rotation =
        Eigen::Quaterniond(uniform(rng), uniform(rng), uniform(rng),
                           uniform(rng))
            .normalized();
    image.cam_from_world.translation =
        Eigen::Vector3d(uniform(rng), uniform(rng), 150 + uniform(rng));
    if (id != 9) {
      for (int k = 0; k < 6; ++k) {
        Point2D p;
        p.xy = Eigen::Vector2d(1000 * (1 + uniform(rng)),
                               900 * (1 + uniform(rng)));
        image.points2D.push_back(p);
      }
    }
    model.AddImage(image);
  }
  for (int k = 0; k < 5; ++k) {
    Point3D point;
    point.xyz = Eigen::Vector3d(uniform(rng), uniform(rng), uniform(rng)) / 3;
    point.color = Vector3ub(k * 50, 255 - k, 7);
    point.error = k == 0 ? -1.0 : uniform(rng) + 1;
    point.track = {{2, static_cast<point2D_t>(k)},
                   {5, static_cast<point2D_t>(5 - k)}};
    model.AddPoint3D(100 + k, point);
  }
  return model;
}

void ExpectSameModel(const Reconstruction& a, const Reconstruction& b,
                     double quaternion_tolerance = 0.0) {
  ASSERT_EQ(a.cameras().size(), b.cameras().size());
  for (const auto& [id, camera] : a.cameras()) {
    const Camera& other = b.camera(id);
    EXPECT_EQ(camera.model_id, other.model_id);
    EXPECT_EQ(camera.width, other.width);
    EXPECT_EQ(camera.height, other.height);
    EXPECT_EQ(camera.params, other.params) << "camera " << id;
  }
  ASSERT_EQ(a.images().size(), b.images().size());
  for (const auto& [id, image] : a.images()) {
    const Image& other = b.image(id);
    EXPECT_EQ(image.name, other.name);
    EXPECT_EQ(image.camera_id, other.camera_id);
    if (quaternion_tolerance == 0.0) {
      EXPECT_EQ(image.cam_from_world.rotation.coeffs(),
                other.cam_from_world.rotation.coeffs());
    } else {
      EXPECT_LT((image.cam_from_world.rotation.coeffs() -
                 other.cam_from_world.rotation.coeffs())
                    .lpNorm<Eigen::Infinity>(),
                quaternion_tolerance);
    }
    EXPECT_EQ(image.cam_from_world.translation,
              other.cam_from_world.translation);
    ASSERT_EQ(image.points2D.size(), other.points2D.size());
    for (size_t k = 0; k < image.points2D.size(); ++k) {
      EXPECT_EQ(image.points2D[k].xy, other.points2D[k].xy);
      EXPECT_EQ(image.points2D[k].point3D_id, other.points2D[k].point3D_id);
    }
  }
  ASSERT_EQ(a.points3D().size(), b.points3D().size());
  for (const auto& [id, point] : a.points3D()) {
    const Point3D& other = b.point3D(id);
    EXPECT_EQ(point.xyz, other.xyz);
    EXPECT_EQ(point.color, other.color);
    EXPECT_EQ(point.error, other.error);
    ASSERT_EQ(point.track.size(), other.track.size());
    for (size_t k = 0; k < point.track.size(); ++k) {
      EXPECT_EQ(point.track[k].image_id, other.track[k].image_id);
      EXPECT_EQ(point.track[k].point2D_idx, other.track[k].point2D_idx);
    }
  }
}

// The FormatError's message, or "" when `read` does not throw one.
std::string FormatErrorOf(const std::function<void()>& read) {
  try {
    read();
  } catch (const FormatError& e) {
    return e.what();
  }
  return "";
}

TEST(ModelIoTest, BinaryRoundTripIsBitExact) {
  const fs::path dir = FreshTempDir("model_binary_round_trip");
  const Reconstruction model = MakeModel();
  WriteModel(dir / "a", model, ModelFormat::kBinary);
  EXPECT_EQ(DetectModelFormat(dir / "a"), ModelFormat::kBinary);
  const Reconstruction read = ReadModel(dir / "a");
  ExpectSameModel(model, read);
  WriteModel(dir / "b", read, ModelFormat::kBinary);
  for (const char* file : {"cameras.bin", "images.bin", "points3D.bin"}) {
    EXPECT_EQ(FileBytes(dir / "a" / file), FileBytes(dir / "b" / file)) << file;
  }
  EXPECT_EQ(testing::CountFiles(dir / "a"), 3u);  // no temporaries left
}

TEST(ModelIoTest, TextRoundTripKeepsFullPrecision) {
  const fs::path dir = FreshTempDir("model_text_round_trip");
  const Reconstruction model = MakeModel();
  WriteModel(dir / "a", model, ModelFormat::kText);
  EXPECT_EQ(DetectModelFormat(dir / "a"), ModelFormat::kText);
  const Reconstruction read = ReadModel(dir / "a");
  ExpectSameModel(model, read);
  WriteModel(dir / "b", read, ModelFormat::kText);
  for (const char* file : {"cameras.txt", "images.txt", "points3D.txt"}) {
    EXPECT_EQ(FileBytes(dir / "a" / file), FileBytes(dir / "b" / file));
  }
  // Text and binary agree.
  WriteModel(dir / "c", read, ModelFormat::kBinary);
  ExpectSameModel(model, ReadModel(dir / "c"));
}

TEST(ModelIoTest, DetectionPrefersBinaryAndNamesWhatIsMissing) {
  const fs::path dir = FreshTempDir("model_detect");
  WriteModel(dir, MakeModel(), ModelFormat::kText);
  WriteModel(dir, MakeModel(), ModelFormat::kBinary);
  EXPECT_EQ(DetectModelFormat(dir), ModelFormat::kBinary);
  fs::remove(dir / "points3D.bin");
  EXPECT_EQ(DetectModelFormat(dir), ModelFormat::kText);
  fs::remove(dir / "points3D.txt");
  try {
    DetectModelFormat(dir);
    FAIL();
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("cameras.bin"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(DetectModelFormat(dir / "nothing"), FileError);
}

TEST(ModelIoTest, EveryTruncationOfABinaryFileIsAFormatError) {
  const fs::path dir = FreshTempDir("model_truncated");
  WriteModel(dir / "good", MakeModel(), ModelFormat::kBinary);
  for (const char* file : {"cameras.bin", "images.bin", "points3D.bin"}) {
    const std::string bytes = FileBytes(dir / "good" / file);
    for (size_t length = 0; length < bytes.size(); ++length) {
      fs::remove_all(dir / "bad");
      fs::copy(dir / "good", dir / "bad");
      WriteBytes(dir / "bad" / file, bytes.substr(0, length));
      const std::string what = FormatErrorOf([&] { ReadModel(dir / "bad"); });
      ASSERT_NE(what, "") << file << " cut to " << length << " bytes";
      EXPECT_NE(what.find(file), std::string::npos) << what;
    }
  }
}

TEST(ModelIoTest, RejectsImpossibleCountsAndTrailingBytes) {
  const fs::path dir = FreshTempDir("model_counts");
  WriteModel(dir, MakeModel(), ModelFormat::kBinary);
  std::string points = FileBytes(dir / "points3D.bin");
  const std::string original = points;
  const uint64_t huge = uint64_t{1} << 60;
  std::memcpy(points.data(), &huge, 8);
  WriteBytes(dir / "points3D.bin", points);
  EXPECT_NE(FormatErrorOf([&] { ReadModel(dir); }).find("bad count"),
            std::string::npos);
  WriteBytes(dir / "points3D.bin", original + "junk");
  EXPECT_NE(FormatErrorOf([&] { ReadModel(dir); }).find("unexpected bytes"),
            std::string::npos);
}

TEST(ModelIoTest, RejectsUnknownCameraModels) {
  const fs::path dir = FreshTempDir("model_unknown_camera");
  WriteModel(dir / "bin", MakeModel(), ModelFormat::kBinary);
  std::string cameras = FileBytes(dir / "bin" / "cameras.bin");
  const int32_t model_id = 42;
  std::memcpy(cameras.data() + 8 + 4, &model_id, 4);
  WriteBytes(dir / "bin" / "cameras.bin", cameras);
  EXPECT_NE(FormatErrorOf([&] {
              ReadModel(dir / "bin");
            }).find("unknown camera model id 42"),
            std::string::npos);

  WriteModel(dir / "txt", MakeModel(), ModelFormat::kText);
  WriteBytes(dir / "txt" / "cameras.txt", "1 THIN_PRISM_FISHEYE 10 10 1 2 3\n");
  const std::string what = FormatErrorOf([&] { ReadModel(dir / "txt"); });
  EXPECT_NE(what.find("cameras.txt:1"), std::string::npos) << what;
  EXPECT_NE(what.find("THIN_PRISM_FISHEYE"), std::string::npos) << what;
}

TEST(ModelIoTest, RejectsDanglingIds) {
  const fs::path dir = FreshTempDir("model_dangling");
  // An image whose camera is missing.
  WriteModel(dir, MakeModel(), ModelFormat::kText);
  WriteBytes(dir / "images.txt", "1 1 0 0 0 0 0 0 3 a.png\n\n");
  std::string what = FormatErrorOf([&] { ReadModel(dir); });
  EXPECT_NE(what.find("images.txt:1: image 1"), std::string::npos) << what;
  EXPECT_NE(what.find("camera 3"), std::string::npos) << what;
  // A track that names an image that is not there.
  WriteModel(dir, MakeModel(), ModelFormat::kText);
  WriteBytes(dir / "points3D.txt", "1 0 0 0 1 2 3 0.5 77 0\n");
  what = FormatErrorOf([&] { ReadModel(dir); });
  EXPECT_NE(what.find("image 77"), std::string::npos) << what;
  // A 2D point that links to a 3D point that does not exist.
  WriteModel(dir, MakeModel(), ModelFormat::kText);
  WriteBytes(dir / "points3D.txt", "");
  what = FormatErrorOf([&] { ReadModel(dir); });
  EXPECT_NE(what.find("missing 3D point"), std::string::npos) << what;
}

TEST(ModelIoTest, RejectsImageNamesThatLeaveTheFolder) {
  const fs::path dir = FreshTempDir("model_names");
  for (const std::string name :
       {"../escape.png", "/etc/passwd", "a/../../b.png", "a//b.png"}) {
    WriteModel(dir, MakeModel(), ModelFormat::kText);
    WriteBytes(dir / "images.txt", "1 1 0 0 0 0 0 0 1 " + name + "\n\n");
    WriteBytes(dir / "points3D.txt", "");
    const std::string what = FormatErrorOf([&] { ReadModel(dir); });
    EXPECT_NE(what.find(name), std::string::npos) << name << ": " << what;
    // And the writer refuses such a model without writing anything.
    Reconstruction model = MakeModel();
    model.images().begin()->second.name = name;
    const fs::path out = dir / "out";
    EXPECT_THROW(WriteModel(out, model, ModelFormat::kBinary), FormatError);
    EXPECT_FALSE(fs::exists(out / "cameras.bin"));
  }
  // Binary readers check the same.
  Reconstruction model = MakeModel();
  WriteModel(dir / "bin", model, ModelFormat::kBinary);
  std::string images = FileBytes(dir / "bin" / "images.bin");
  const size_t at = images.find("t0_p02.png");
  ASSERT_NE(at, std::string::npos);
  images.replace(at, 3, "../");
  WriteBytes(dir / "bin" / "images.bin", images);
  EXPECT_NE(FormatErrorOf([&] { ReadModel(dir / "bin"); }).find("'..'"),
            std::string::npos);
}

TEST(ModelIoTest, RejectsNonFiniteValuesAndTheZeroQuaternion) {
  const fs::path dir = FreshTempDir("model_non_finite");
  for (const std::string& pose :
       {"nan 0 0 0 0 0 0", "1 0 0 0 0 inf 0", "0 0 0 0 0 0 0"}) {
    WriteModel(dir, MakeModel(), ModelFormat::kText);
    WriteBytes(dir / "images.txt", "1 " + pose + " 1 a.png\n\n");
    WriteBytes(dir / "points3D.txt", "");
    const std::string what = FormatErrorOf([&] { ReadModel(dir); });
    EXPECT_NE(what.find("images.txt:1"), std::string::npos) << pose << what;
  }
  // Binary: a NaN in the first image's qvec (after its 4-byte id).
  WriteModel(dir / "bin", MakeModel(), ModelFormat::kBinary);
  std::string images = FileBytes(dir / "bin" / "images.bin");
  const double nan = std::nan("");
  images.replace(8 + 4, sizeof(double),
                 std::string(reinterpret_cast<const char*>(&nan), 8));
  WriteBytes(dir / "bin" / "images.bin", images);
  EXPECT_NE(FormatErrorOf([&] { ReadModel(dir / "bin"); }).find("not finite"),
            std::string::npos);
}

TEST(ModelIoTest, TextWriterRefusesNamesWithSpaces) {
  const fs::path dir = FreshTempDir("model_space");
  Reconstruction model = MakeModel();
  model.images().begin()->second.name = "my image.png";
  EXPECT_THROW(WriteModel(dir / "t", model, ModelFormat::kText), FormatError);
  WriteModel(dir / "b", model, ModelFormat::kBinary);
  EXPECT_EQ(ReadModel(dir / "b").image(2).name, "my image.png");
}

TEST(ModelIoTest, TextParseErrorsNameFileAndLine) {
  const fs::path dir = FreshTempDir("model_text_errors");
  WriteModel(dir, MakeModel(), ModelFormat::kText);
  WriteBytes(dir / "cameras.txt", "# header\n1 PINHOLE 640 480 1 2 3\n");
  std::string what = FormatErrorOf([&] { ReadModel(dir); });
  EXPECT_NE(what.find("cameras.txt:2"), std::string::npos) << what;
  WriteBytes(dir / "cameras.txt", "1 PINHOLE 640 480 1 2 3 x\n");
  what = FormatErrorOf([&] { ReadModel(dir); });
  EXPECT_NE(what.find("\"x\""), std::string::npos) << what;
}

// Our files through the real colmap model_converter and back.
TEST(ModelIoColmapTest, ColmapConverterReadsOursAndWeReadTheirs) {
  ENTO3D_SKIP_WITHOUT_COLMAP();
  const fs::path dir = FreshTempDir("model_colmap_round_trip");
  const Reconstruction model = MakeModel();
  WriteModel(dir / "ours_bin", model, ModelFormat::kBinary);
  WriteModel(dir / "ours_txt", model, ModelFormat::kText);
  fs::create_directories(dir / "theirs_txt");
  fs::create_directories(dir / "theirs_bin");
  testing::RunColmap(
      "model_converter",
      {"--input_path", (dir / "ours_bin").string(), "--output_path",
       (dir / "theirs_txt").string(), "--output_type", "TXT"},
      dir);
  testing::RunColmap(
      "model_converter",
      {"--input_path", (dir / "ours_txt").string(), "--output_path",
       (dir / "theirs_bin").string(), "--output_type", "BIN"},
      dir);
  // colmap renormalises quaternions on reading: allow an ulp or two there.
  const Reconstruction from_txt = ReadModel(dir / "theirs_txt");
  const Reconstruction from_bin = ReadModel(dir / "theirs_bin");
  ExpectSameModel(model, from_txt, 1e-15);
  ExpectSameModel(model, from_bin, 1e-15);
  // Their binary, read and written by us, is read by colmap again.
  WriteModel(dir / "again", from_bin, ModelFormat::kBinary);
  testing::RunColmap("model_analyzer", {"--path", (dir / "again").string()},
                     dir);
}

}  // namespace
}  // namespace ento3d
