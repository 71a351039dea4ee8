#include "core/ply_io.h"

#include <cmath>
#include <fstream>

#include <gtest/gtest.h>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/test_util.h"

namespace ento3d {
namespace {

PointCloud SomeCloud(size_t n) {
  PointCloud cloud;
  for (size_t i = 0; i < n; ++i) {
    cloud.points.emplace_back(0.5f * i, -1.25f * i, 3.0f + i);
    cloud.normals.push_back(Eigen::Vector3f(i, 1, 2).normalized());
    cloud.colors.emplace_back(i % 256, 255 - i % 256, 7);
    cloud.labels.push_back(static_cast<int32_t>(i % 5));
  }
  return cloud;
}

TriangleMesh Tetrahedron() {
  TriangleMesh mesh;
  mesh.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  mesh.faces = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  mesh.face_labels = {1, 2, 3, 4};
  mesh.colors = {{1, 2, 3}, {4, 5, 6}, {7, 8, 9}, {10, 11, 12}};
  return mesh;
}

void ExpectSameCloud(const PointCloud& a, const PointCloud& b) {
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a.points[i], b.points[i]);
    EXPECT_NEAR((a.normals[i] - b.normals[i]).norm(), 0, 1e-6);
    EXPECT_EQ(a.colors[i], b.colors[i]);
    EXPECT_EQ(a.labels[i], b.labels[i]);
  }
}

TEST(PlyIo, BinaryCloudRoundTripIsExact) {
  const auto dir = testing::FreshTempDir("ply_binary");
  const PointCloud cloud = SomeCloud(1000);
  WritePlyPointCloud(dir / "cloud.ply", cloud);
  ExpectSameCloud(cloud, ReadPlyPointCloud(dir / "cloud.ply"));
}

TEST(PlyIo, AsciiCloudRoundTrip) {
  const auto dir = testing::FreshTempDir("ply_ascii");
  const PointCloud cloud = SomeCloud(50);
  WritePlyPointCloud(dir / "cloud.ply", cloud, PlyFormat::kAscii);
  ExpectSameCloud(cloud, ReadPlyPointCloud(dir / "cloud.ply"));
}

TEST(PlyIo, MeshRoundTripKeepsFacesAndLabels) {
  const auto dir = testing::FreshTempDir("ply_mesh");
  const TriangleMesh mesh = Tetrahedron();
  for (PlyFormat format : {PlyFormat::kBinaryLittleEndian, PlyFormat::kAscii}) {
    WritePlyMesh(dir / "mesh.ply", mesh, format);
    const TriangleMesh back = ReadPlyMesh(dir / "mesh.ply");
    EXPECT_EQ(back.vertices, mesh.vertices);
    EXPECT_EQ(back.faces, mesh.faces);
    EXPECT_EQ(back.face_labels, mesh.face_labels);
    EXPECT_EQ(back.colors, mesh.colors);
    EXPECT_NEAR(back.SurfaceArea(), 1.5 + std::sqrt(3.0) / 2, 1e-6);
  }
}

TEST(PlyIo, ReadsForeignFilesWithDoublesQuadsAndExtraElements) {
  const auto dir = testing::FreshTempDir("ply_foreign");
  WriteFileAtomically(dir / "quad.ply",
                      "ply\nformat ascii 1.0\ncomment from elsewhere\n"
                      "element vertex 4\nproperty double x\nproperty double y\n"
                      "property double z\nproperty float intensity\n"
                      "element face 1\nproperty list uchar uint vertex_index\n"
                      "element camera 1\nproperty float f\nend_header\n"
                      "0 0 0 1\n1 0 0 1\n1 1 0 1\n0 1 0 1\n4 0 1 2 3\n35.0\n");
  const TriangleMesh mesh = ReadPlyMesh(dir / "quad.ply");
  ASSERT_EQ(mesh.faces.size(), 2u);
  EXPECT_NEAR(mesh.SurfaceArea(), 1.0, 1e-9);
  EXPECT_TRUE(mesh.colors.empty());
}

TEST(PlyIo, AsciiReadsNanAndRejectsJunk) {
  const auto dir = testing::FreshTempDir("ply_nan");
  const std::string header =
      "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\n"
      "property float y\nproperty float z\nend_header\n";
  WriteFileAtomically(dir / "nan.ply", header + "0 nan 1\n2 3 inf\n");
  const PointCloud cloud = ReadPlyPointCloud(dir / "nan.ply");
  ASSERT_EQ(cloud.size(), 2u);
  EXPECT_TRUE(std::isnan(cloud.points[0].y()));
  EXPECT_TRUE(std::isinf(cloud.points[1].z()));
  WriteFileAtomically(dir / "junk.ply", header + "0 zero 1\n2 3 4\n");
  try {
    ReadPlyPointCloud(dir / "junk.ply");
    FAIL();
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("'zero' is not a number"),
              std::string::npos)
        << e.what();
  }
}

TEST(PlyIo, ShortBodyIsAnErrorNamingTheFile) {
  const auto dir = testing::FreshTempDir("ply_short");
  WritePlyPointCloud(dir / "full.ply", SomeCloud(100));
  std::string bytes = ReadFileToString(dir / "full.ply");
  bytes.resize(bytes.size() - 50);
  WriteFileAtomically(dir / "short.ply", bytes);
  try {
    ReadPlyPointCloud(dir / "short.ply");
    FAIL() << "expected FormatError";
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("short.ply"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("body ends early"), std::string::npos)
        << e.what();
  }
}

TEST(PlyIo, MalformedFilesAreFormatErrors) {
  const auto dir = testing::FreshTempDir("ply_bad");
  WriteFileAtomically(dir / "a.ply", "not a ply\n");
  EXPECT_THROW(ReadPlyPointCloud(dir / "a.ply"), FormatError);
  WriteFileAtomically(dir / "b.ply",
                      "ply\nformat ascii 1.0\nelement vertex 2\n");
  EXPECT_THROW(ReadPlyPointCloud(dir / "b.ply"), FormatError);
  WriteFileAtomically(
      dir / "c.ply",
      "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n"
      "property float y\nproperty float z\nelement face 1\n"
      "property list uchar int vertex_indices\nend_header\n0 0 0\n3 0 1 7\n");
  EXPECT_THROW(ReadPlyMesh(dir / "c.ply"), FormatError);
  EXPECT_THROW(ReadPlyPointCloud(dir / "missing.ply"), FileError);
}

TEST(PlyIo, FailedWriteLeavesOldFileIntact) {
  const auto dir = testing::FreshTempDir("ply_atomic");
  WritePlyPointCloud(dir / "cloud.ply", SomeCloud(10));
  PointCloud broken = SomeCloud(10);
  broken.colors.pop_back();  // inconsistent: refused before anything is written
  EXPECT_THROW(WritePlyPointCloud(dir / "cloud.ply", broken), Error);
  EXPECT_EQ(ReadPlyPointCloud(dir / "cloud.ply").size(), 10u);
  EXPECT_EQ(testing::CountFiles(dir), 1u);
}

}  // namespace
}  // namespace ento3d
