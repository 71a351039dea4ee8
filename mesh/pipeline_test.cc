#include "mesh/mesh_pipeline.h"

#include <set>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/ply_io.h"
#include "core/test_util.h"
#include "mesh/glb_io.h"
#include "mesh/mesh_export.h"
#include "mesh/test_shapes.h"
#include "mesh/vertex_colour.h"

namespace ento3d {
namespace {

PointCloud ColouredEllipsoid(size_t n) {
  PointCloud cloud = testing::SampleEllipsoid(n, {2.0, 1.0, 0.8}, 0.002);
  for (const Eigen::Vector3f& p : cloud.points)
    cloud.colors.push_back(p.x() > 0 ? Vector3ub(200, 30, 30)
                                     : Vector3ub(30, 30, 200));
  return cloud;
}

TEST(Pipeline, WritesEveryFileWithProvenance) {
  const auto dir = testing::FreshTempDir("mesh_pipeline_files");
  PointCloud cloud = ColouredEllipsoid(15000);
  cloud.normals.clear();  // estimated and MST-oriented
  MeshPipelineOptions options;
  options.surface.method = SurfaceMethod::kPoisson;
  options.simplify.target_faces = 1200;
  options.web_budget_bytes = 20000;
  MeshInputs inputs;
  inputs.cloud_source = "synthetic.ply";
  inputs.input_files = {"synthetic.ply"};
  MeshPipelineSummary summary;
  const TriangleMesh mesh =
      RunMeshPipeline(cloud, inputs, options, dir / "mesh", &summary);
  EXPECT_TRUE(summary.topology.IsWatertight()) << summary.Report();
  EXPECT_LE(mesh.faces.size(), 1200u);
  EXPECT_EQ(summary.colour.source, "cloud");
  for (const char* name : {"mesh.ply", "mesh.obj", "mesh.mtl", "mesh.stl",
                           "mesh.glb", "mesh.json"})
    EXPECT_TRUE(std::filesystem::exists(dir / "mesh" / name)) << name;
  EXPECT_LE(std::filesystem::file_size(dir / "mesh" / "mesh.glb"), 20000u);
  const TriangleMesh web = ReadGlb(dir / "mesh" / "mesh.glb");
  EXPECT_EQ(web.faces.size(), summary.web_faces);
  EXPECT_LT(web.faces.size(), mesh.faces.size());
  // Colours survive: +x is red, -x blue.
  const TriangleMesh ply = ReadPlyMesh(dir / "mesh" / "mesh.ply");
  ASSERT_EQ(ply.colors.size(), ply.vertices.size());
  for (size_t i = 0; i < ply.vertices.size(); ++i) {
    if (ply.vertices[i].x() > 0.2f) {
      EXPECT_GT(ply.colors[i][0], 150);
    } else if (ply.vertices[i].x() < -0.2f) {
      EXPECT_GT(ply.colors[i][2], 150);
    }
  }
  const auto sidecar =
      nlohmann::json::parse(ReadFileToString(dir / "mesh" / "mesh.json"));
  EXPECT_EQ(sidecar["units"], "mm");
  EXPECT_EQ(sidecar["glb"]["units"], "m");
  EXPECT_DOUBLE_EQ(sidecar["glb"]["node_scale"].get<double>(), 0.001);
  EXPECT_LE(sidecar["glb"]["bytes"].get<size_t>(),
            sidecar["glb"]["budget_bytes"].get<size_t>());
  EXPECT_EQ(sidecar["provenance"]["input_files"][0], "synthetic.ply");
  EXPECT_FALSE(
      sidecar["provenance"]["versions"]["cgal"].get<std::string>().empty());
  EXPECT_EQ(sidecar["provenance"]["steps"]["cleanup"]["orientation"], "mst");
  EXPECT_EQ(sidecar["watertight"], true);
  // Ellipsoid volume 4/3 pi abc within 2%.
  const double volume = 4.0 / 3.0 * M_PI * 2.0 * 1.0 * 0.8;
  EXPECT_NEAR(SignedVolume(ply), volume, 0.02 * volume);
}

// A fine grid, which decimation coarsens, and `islands` lone triangles,
// which it cannot: their vertices weigh more and more in the web mesh.
TriangleMesh GridWithIslands(int n, int islands) {
  TriangleMesh mesh;
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x)
      mesh.vertices.emplace_back(x * 0.1f, y * 0.1f, 0.0f);
  for (int y = 0; y + 1 < n; ++y) {
    for (int x = 0; x + 1 < n; ++x) {
      const int i = y * n + x;
      mesh.faces.emplace_back(i, i + 1, i + n + 1);
      mesh.faces.emplace_back(i, i + n + 1, i + n);
    }
  }
  for (int k = 0; k < islands; ++k) {
    const int i = static_cast<int>(mesh.vertices.size());
    const float x = (k % 50) * 0.3f, y = (k / 50) * 0.3f;
    mesh.vertices.emplace_back(x, y, 5.0f);
    mesh.vertices.emplace_back(x + 0.1f, y, 5.0f);
    mesh.vertices.emplace_back(x, y + 0.1f, 5.0f);
    mesh.faces.emplace_back(i, i + 1, i + 2);
  }
  mesh.colors.assign(mesh.vertices.size(), Vector3ub(90, 60, 30));
  return mesh;
}

TEST(Pipeline, TheWebMeshFitsItsBudgetWhenDecimationChangesTheVertexRatio) {
  const TriangleMesh mesh = GridWithIslands(60, 500);
  const size_t budget =
      GlbSizeBytes(mesh.vertices.size(), mesh.faces.size(), true, true) / 4;
  // One decimation to the face count the full mesh's ratio predicts
  // overshoots: the islands keep their three vertices per face.
  MeshSimplifyOptions once;
  once.target_faces = WebFaceBudget(mesh, budget);
  MeshSimplifySummary summary;
  const TriangleMesh first = SimplifyMesh(mesh, once, &summary);
  EXPECT_GT(GlbSizeBytes(first.vertices.size(), first.faces.size(), true, true),
            budget);
  const TriangleMesh web = WebMesh(mesh, budget, &summary);
  const auto dir = testing::FreshTempDir("mesh_web_budget");
  WriteGlb(dir / "web.glb", web);
  EXPECT_LE(std::filesystem::file_size(dir / "web.glb"), budget);
  // Not decimated much further than needed.
  EXPECT_GT(std::filesystem::file_size(dir / "web.glb"), budget * 8 / 10);
  EXPECT_EQ(web.colors.size(), web.vertices.size());
}

TEST(Pipeline, BadInputLeavesNoFiles) {
  const auto dir = testing::FreshTempDir("mesh_pipeline_bad");
  MeshInputs inputs;
  inputs.cloud_source = "fused.ply";
  MeshPipelineSummary summary;
  EXPECT_THROW(RunMeshPipeline(PointCloud{}, inputs, MeshPipelineOptions{},
                               dir / "mesh", &summary),
               Error);
  PointCloud three;
  three.points = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  EXPECT_THROW(RunMeshPipeline(three, inputs, MeshPipelineOptions{},
                               dir / "mesh", &summary),
               Error);
  MeshPipelineOptions skip;
  skip.skip_cleanup = true;
  skip.surface.method = SurfaceMethod::kPoisson;  // needs the normals
  PointCloud no_normals = testing::SampleEllipsoid(500, {1, 1, 1});
  no_normals.normals.clear();
  EXPECT_THROW(
      RunMeshPipeline(no_normals, inputs, skip, dir / "mesh", &summary), Error);
  EXPECT_FALSE(std::filesystem::exists(dir / "mesh" / "mesh.ply"));
  MeshPipelineOptions bad;
  bad.web_budget_bytes = 10;
  EXPECT_THROW(RunMeshPipeline(ColouredEllipsoid(2000), inputs, bad,
                               dir / "mesh", &summary),
               OptionError);
}

// One camera at z = -10 looking +z at a unit sphere with a small sphere
// hidden behind it; the image is uniformly red.
TEST(VertexColour, OccludedVerticesTakeNoColourFromTheView) {
  TriangleMesh front = testing::IcoSphere(3, 1.0f);
  TriangleMesh hidden = testing::IcoSphere(3, 0.5f);
  for (Eigen::Vector3f& v : hidden.vertices) v.z() += 3.0f;
  const size_t front_vertices = front.vertices.size();
  TriangleMesh mesh = front;
  mesh.Append(hidden);
  Reconstruction scene;
  Camera camera =
      Camera::FromFocalLength(CameraModelId::kPinhole, 800.0, 400, 300);
  camera.camera_id = 1;
  scene.AddCamera(camera);
  auto add_view = [&](image_t id, double z) {
    Image image;
    image.image_id = id;
    image.name = "v" + std::to_string(id);
    image.camera_id = 1;
    // Looking along -z from +z (180 degrees about y) or +z from -z.
    const Eigen::Quaterniond r = z < 0 ? Eigen::Quaterniond::Identity()
                                       : Eigen::Quaterniond(Eigen::AngleAxisd(
                                             M_PI, Eigen::Vector3d::UnitY()));
    image.cam_from_world = Rigid3(r, -(r * Eigen::Vector3d(0, 0, z)));
    scene.AddImage(image);
  };
  add_view(1, -10.0);
  std::map<image_t, cv::Mat> images;
  images[1] = cv::Mat(300, 400, CV_8UC3, cv::Scalar(0, 0, 255));  // BGR red
  VertexColourSummary summary;
  ColourFromViews(scene, images, VertexColourOptions{}, &mesh, &summary);
  // Within 75 degrees of the camera: about (1 - cos 75) / 2 = 37% of the
  // big sphere; none of the hidden one.
  EXPECT_GT(summary.coloured_vertices, front_vertices / 4);
  EXPECT_LT(summary.coloured_vertices, front_vertices / 2);
  // A second view from behind, blue, colours the hidden sphere's back.
  add_view(2, 13.0);
  images[2] = cv::Mat(300, 400, CV_8UC3, cv::Scalar(255, 0, 0));
  ColourFromViews(scene, images, VertexColourOptions{}, &mesh, &summary);
  size_t blue_hidden = 0;
  for (size_t i = front_vertices; i < mesh.vertices.size(); ++i) {
    if (mesh.vertices[i].z() > 3.2f && mesh.colors[i][2] > 200) ++blue_hidden;
  }
  EXPECT_GT(blue_hidden, 50u);
  // The front of the big sphere stays red.
  for (size_t i = 0; i < front_vertices; ++i) {
    if (mesh.vertices[i].z() < -0.5f) {
      EXPECT_EQ(mesh.colors[i][0], 255);
    }
  }
  images[2] = cv::Mat(10, 10, CV_8UC3);
  EXPECT_THROW(ColourFromViews(scene, images, {}, &mesh, &summary), Error);
}

// The declared options (the flags of `ento3d mesh`): every field once, under
// a name of its own; the flag names rig.yaml files use are kept; the
// defaults pass; an error names the flag.
TEST(MeshPipelineOptions, DeclaredOncePerFieldWithTheFlagNames) {
  const OptionSet<MeshPipelineOptions> set =
      DeclaredOptions<MeshPipelineOptions>();
  std::set<std::string> names;
  for (const OptionField& field : set.fields())
    EXPECT_TRUE(names.insert(field.name).second) << field.name;
  EXPECT_EQ(names.size(), 44u);
  for (const char* flag :
       {"voxel",          "outlier-k",        "outlier-std",
        "outlier-local",  "radius",           "radius-neighbours",
        "smooth-k",       "smooth-robust",    "recompute-normals",
        "no-clean",       "method",           "trim",
        "poisson-radius", "poisson-distance", "af-max-edge",
        "af-stop-after",  "hole-edges",       "close",
        "mesh-smooth",    "target-faces",     "max-error"})
    EXPECT_EQ(names.count(flag), 1u) << flag;
  std::string error;
  EXPECT_TRUE(MeshPipelineOptions{}.Check(&error)) << error;
  MeshPipelineOptions bad;
  bad.colour.max_views = 0;
  EXPECT_FALSE(bad.Check(&error));
  EXPECT_NE(error.find("colour-max-views = 0"), std::string::npos) << error;
  bad = MeshPipelineOptions{};
  bad.smoothing.mu = -0.4;  // |mu| must exceed lambda = 0.5
  EXPECT_FALSE(bad.Check(&error));
  EXPECT_NE(error.find("mesh-smooth-mu"), std::string::npos) << error;
}

}  // namespace
}  // namespace ento3d
