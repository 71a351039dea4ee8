#include <cstring>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/mesh_topology.h"
#include "core/ply_io.h"
#include "core/test_util.h"
#include "mesh/glb_io.h"
#include "mesh/mesh_export.h"
#include "mesh/test_shapes.h"

namespace ento3d {
namespace {

TriangleMesh ColouredSphere() {
  TriangleMesh mesh = testing::IcoSphere(3, 2.5f);
  for (const Eigen::Vector3f& v : mesh.vertices)
    mesh.colors.push_back(
        ((v / 2.5f + Eigen::Vector3f::Ones()) * 127.0f).cast<uint8_t>());
  mesh.normals = ComputeVertexNormals(mesh);
  return mesh;
}

TEST(Export, GlbParsesBackWithTheRightCounts) {
  const auto dir = testing::FreshTempDir("mesh_export_glb");
  const TriangleMesh mesh = ColouredSphere();
  WriteGlb(dir / "m.glb", mesh);
  const std::string bytes = ReadFileToString(dir / "m.glb");
  EXPECT_EQ(bytes.size() % 4, 0u);
  EXPECT_EQ(bytes.substr(0, 4), "glTF");
  EXPECT_LE(bytes.size(),
            GlbSizeBytes(mesh.vertices.size(), mesh.faces.size(), true, true));
  const TriangleMesh back = ReadGlb(dir / "m.glb");
  ASSERT_EQ(back.vertices.size(), mesh.vertices.size());
  ASSERT_EQ(back.faces.size(), mesh.faces.size());
  ASSERT_EQ(back.normals.size(), mesh.vertices.size());
  ASSERT_EQ(back.colors.size(), mesh.vertices.size());
  for (size_t i = 0; i < mesh.vertices.size(); ++i) {
    EXPECT_EQ(back.vertices[i], mesh.vertices[i]);
    EXPECT_EQ(back.colors[i], mesh.colors[i]);
  }
  for (size_t f = 0; f < mesh.faces.size(); ++f)
    EXPECT_EQ(back.faces[f], mesh.faces[f]);
  // The JSON chunk states the units and the POSITION bounds.
  uint32_t json_length = 0;
  std::memcpy(&json_length, bytes.data() + 12, 4);
  const std::string json = bytes.substr(20, json_length);
  EXPECT_NE(json.find("\"units\":\"millimetres\""), std::string::npos);
  EXPECT_NE(json.find("\"min\""), std::string::npos);
  // glTF's unit is the metre: the node scales the mm vertices by 0.001.
  const nlohmann::json gltf = nlohmann::json::parse(json);
  const nlohmann::json scale = gltf.at("nodes").at(0).at("scale");
  ASSERT_EQ(scale.size(), 3u);
  for (const auto& s : scale) EXPECT_DOUBLE_EQ(s.get<double>(), 0.001);
}

// A glTF from elsewhere, without our mm note, is read as metres (times its
// node's scale) and returned in millimetres.
TEST(Export, ForeignGlbInMetresIsReadAsMillimetres) {
  const auto dir = testing::FreshTempDir("mesh_export_glb_metres");
  const TriangleMesh mesh = ColouredSphere();
  WriteGlb(dir / "m.glb", mesh);
  const std::string bytes = ReadFileToString(dir / "m.glb");
  uint32_t json_length = 0;
  std::memcpy(&json_length, bytes.data() + 12, 4);
  nlohmann::json gltf = nlohmann::json::parse(bytes.substr(20, json_length));
  gltf["asset"].erase("extras");
  gltf["nodes"][0]["scale"] = {2.0, 2.0, 2.0};
  std::string text = gltf.dump();
  text.resize((text.size() + 3) & ~size_t(3), ' ');
  const std::string bin = bytes.substr(20 + json_length);
  std::string out = bytes.substr(0, 12);
  const uint32_t total = uint32_t(12 + 8 + text.size() + bin.size());
  const uint32_t length = uint32_t(text.size());
  std::memcpy(&out[8], &total, 4);
  out.append(reinterpret_cast<const char*>(&length), 4);
  out += bytes.substr(16, 4) + text + bin;
  WriteFileAtomically(dir / "metres.glb", out);
  const TriangleMesh back = ReadGlb(dir / "metres.glb");
  ASSERT_EQ(back.vertices.size(), mesh.vertices.size());
  for (size_t i = 0; i < mesh.vertices.size(); ++i)
    EXPECT_NEAR((back.vertices[i] - 2000.0f * mesh.vertices[i]).norm(), 0.0f,
                1e-3f * (1.0f + mesh.vertices[i].norm()));
}

TEST(Export, CorruptGlbIsRejected) {
  const auto dir = testing::FreshTempDir("mesh_export_bad_glb");
  WriteGlb(dir / "m.glb", ColouredSphere());
  const std::string bytes = ReadFileToString(dir / "m.glb");
  WriteFileAtomically(dir / "short.glb", bytes.substr(0, bytes.size() - 8));
  EXPECT_THROW(ReadGlb(dir / "short.glb"), FormatError);
  std::string bad_magic = bytes;
  bad_magic[0] = 'x';
  WriteFileAtomically(dir / "magic.glb", bad_magic);
  EXPECT_THROW(ReadGlb(dir / "magic.glb"), FormatError);
  EXPECT_THROW(WriteGlb(dir / "empty.glb", TriangleMesh{}), Error);
}

TEST(Export, ObjRoundTripKeepsCountsAndColours) {
  const auto dir = testing::FreshTempDir("mesh_export_obj");
  const TriangleMesh mesh = ColouredSphere();
  WriteObjMesh(dir / "m.obj", mesh);
  EXPECT_TRUE(std::filesystem::exists(dir / "m.mtl"));
  const TriangleMesh back = ReadObjMesh(dir / "m.obj");
  ASSERT_EQ(back.vertices.size(), mesh.vertices.size());
  ASSERT_EQ(back.faces.size(), mesh.faces.size());
  ASSERT_EQ(back.colors.size(), mesh.colors.size());
  EXPECT_EQ(back.normals.size(), mesh.normals.size());
  for (size_t i = 0; i < mesh.vertices.size(); ++i) {
    EXPECT_LT((back.vertices[i] - mesh.vertices[i]).norm(), 1e-5f);
    EXPECT_EQ(back.colors[i], mesh.colors[i]);
  }
  EXPECT_NEAR(back.SurfaceArea(), mesh.SurfaceArea(), 1e-4);
  WriteFileAtomically(dir / "bad.obj", "v 0 0 0\nv 1 0 0\nf 1 2 7\n");
  EXPECT_THROW(ReadObjMesh(dir / "bad.obj"), FormatError);
}

TEST(Export, StlRoundTripKeepsCounts) {
  const auto dir = testing::FreshTempDir("mesh_export_stl");
  const TriangleMesh mesh = ColouredSphere();
  WriteStlMesh(dir / "m.stl", mesh);
  EXPECT_EQ(std::filesystem::file_size(dir / "m.stl"),
            84 + 50 * mesh.faces.size());
  const TriangleMesh back = ReadStlMesh(dir / "m.stl");
  EXPECT_EQ(back.vertices.size(), mesh.vertices.size());
  EXPECT_EQ(back.faces.size(), mesh.faces.size());
  EXPECT_TRUE(AnalyzeTopology(back).IsWatertight());
  EXPECT_NEAR(SignedVolume(back), SignedVolume(mesh), 1e-4);
  const std::string bytes = ReadFileToString(dir / "m.stl");
  WriteFileAtomically(dir / "short.stl", bytes.substr(0, 200));
  EXPECT_THROW(ReadStlMesh(dir / "short.stl"), FormatError);
}

TEST(Export, ReadMeshFileDispatchesByExtension) {
  const auto dir = testing::FreshTempDir("mesh_export_any");
  const TriangleMesh mesh = ColouredSphere();
  WritePlyMesh(dir / "m.ply", mesh);
  WriteGlb(dir / "m.glb", mesh);
  EXPECT_EQ(ReadMeshFile(dir / "m.ply").faces.size(), mesh.faces.size());
  EXPECT_EQ(ReadMeshFile(dir / "m.glb").faces.size(), mesh.faces.size());
  EXPECT_THROW(ReadMeshFile(dir / "m.xyz"), FormatError);
}

}  // namespace
}  // namespace ento3d
