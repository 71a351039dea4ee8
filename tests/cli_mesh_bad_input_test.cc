// `ento3d mesh` and `ento3d measure` on bad input: an empty or tiny cloud,
// NaN coordinates, a cloud without normals when the clean-up is skipped, a
// non-manifold mesh: exit 2 with one line naming the file and the problem,
// and no mesh written. An open mesh is measured, but without a volume. And
// a good cloud's summary is printed once (steps on stderr, result on stdout).
#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "core/atomic_file.h"
#include "core/ply_io.h"
#include "core/test_util.h"
#include "tests/cli_runner.h"

namespace ento3d {
namespace {

namespace fs = std::filesystem;
using testing::RunEnto3d;

void ExpectCleanFailure(const std::vector<std::string>& args,
                        const std::vector<std::string>& needles) {
  const testing::CliResult result = RunEnto3d(args);
  EXPECT_EQ(result.exit_code, 2) << result.err;
  EXPECT_EQ(std::count(result.err.begin(), result.err.end(), '\n'), 1)
      << result.err;
  for (const std::string& needle : needles)
    EXPECT_NE(result.err.find(needle), std::string::npos)
        << "stderr lacks '" << needle << "': " << result.err;
}

// Points on a unit sphere (a Fibonacci lattice), optionally with normals.
PointCloud Sphere(int n, bool normals) {
  PointCloud cloud;
  for (int i = 0; i < n; ++i) {
    const double z = 1.0 - 2.0 * (i + 0.5) / n;
    const double r = std::sqrt(1.0 - z * z);
    const double phi = i * M_PI * (3.0 - std::sqrt(5.0));
    cloud.points.emplace_back(r * std::cos(phi), r * std::sin(phi), z);
    if (normals) cloud.normals.push_back(cloud.points.back());
  }
  return cloud;
}

// A closed unit cube, outward faces.
TriangleMesh Cube() {
  TriangleMesh mesh;
  for (int i = 0; i < 8; ++i)
    mesh.vertices.emplace_back(i & 1, (i >> 1) & 1, (i >> 2) & 1);
  mesh.faces = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6},
                {0, 1, 4}, {1, 5, 4}, {2, 6, 3}, {3, 6, 7},
                {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  return mesh;
}

TEST(CliMeshBadInput, EmptyTinyAndNanClouds) {
  const fs::path dir = testing::FreshTempDir("cli_mesh_bad_clouds");
  WritePlyPointCloud(dir / "empty.ply", PointCloud{});
  ExpectCleanFailure({"mesh", (dir / "empty.ply").string()},
                     {"empty.ply", "empty"});
  WritePlyPointCloud(dir / "tiny.ply", Sphere(5, false));
  ExpectCleanFailure({"mesh", (dir / "tiny.ply").string()}, {"tiny.ply"});
  PointCloud nan = Sphere(50, false);
  for (Eigen::Vector3f& p : nan.points) p.x() = std::nanf("");
  WritePlyPointCloud(dir / "nan.ply", nan);
  ExpectCleanFailure({"mesh", (dir / "nan.ply").string()}, {"nan.ply"});
  // Skipping the clean-up leaves NaN points in: the surface step says so.
  PointCloud some_nan = Sphere(500, true);
  some_nan.points[7].y() = std::nanf("");
  WritePlyPointCloud(dir / "some_nan.ply", some_nan);
  ExpectCleanFailure({"mesh", (dir / "some_nan.ply").string(), "--no-clean"},
                     {"some_nan.ply", "non-finite"});
  EXPECT_FALSE(fs::exists(dir / "mesh" / "mesh.ply"));
}

TEST(CliMeshBadInput, NoNormalsWithoutCleanUp) {
  const fs::path dir = testing::FreshTempDir("cli_mesh_no_normals");
  WritePlyPointCloud(dir / "bare.ply", Sphere(2000, false));
  ExpectCleanFailure({"mesh", (dir / "bare.ply").string(), "--no-clean",
                      "--method", "poisson"},
                     {"bare.ply", "no normals"});
  EXPECT_FALSE(fs::exists(dir / "mesh" / "mesh.ply"));
}

TEST(CliMesh, StepsAreLoggedOnceAndTheResultGoesToStdout) {
  const fs::path dir = testing::FreshTempDir("cli_mesh_summary");
  WritePlyPointCloud(dir / "sphere.ply", Sphere(4000, true));
  const testing::CliResult result =
      RunEnto3d({"mesh", (dir / "sphere.ply").string(), "--out",
                 (dir / "mesh").string(), "--no-clean"});
  ASSERT_EQ(result.exit_code, 0) << result.err;
  EXPECT_TRUE(fs::exists(dir / "mesh" / "mesh.ply"));
  // Each step's line once, on stderr; stdout repeats none of them.
  for (const char* step : {"surface (", "repair: ", "colour ("}) {
    EXPECT_NE(result.err.find(step), std::string::npos) << result.err;
    EXPECT_EQ(result.out.find(step), std::string::npos) << result.out;
  }
  EXPECT_NE(result.out.find("result: "), std::string::npos) << result.out;
  EXPECT_EQ(result.err.find("result: "), std::string::npos) << result.err;
  EXPECT_NE(result.out.find("wrote "), std::string::npos) << result.out;
}

TEST(CliMeasureBadInput, NonManifoldMeshIsRefused) {
  const fs::path dir = testing::FreshTempDir("cli_measure_fin");
  TriangleMesh fin = Cube();
  fin.vertices.emplace_back(0.5f, -1.0f, 0.0f);  // a third face on edge 0-1
  fin.faces.emplace_back(0, 1, 8);
  WritePlyMesh(dir / "fin.ply", fin);
  ExpectCleanFailure({"measure", (dir / "fin.ply").string()},
                     {"fin.ply", "manifold"});
  EXPECT_FALSE(fs::exists(dir / "measurements.json"));
}

TEST(CliMeasure, OpenMeshHasAreaButNoVolume) {
  const fs::path dir = testing::FreshTempDir("cli_measure_open");
  TriangleMesh open = Cube();
  open.faces.pop_back();
  WritePlyMesh(dir / "open.ply", open);
  const testing::CliResult result =
      RunEnto3d({"measure", (dir / "open.ply").string(), "--json",
                 (dir / "m.json").string()});
  ASSERT_EQ(result.exit_code, 0) << result.err;
  EXPECT_NE(result.out.find("none: open"), std::string::npos) << result.out;
  const std::string json = ReadFileToString(dir / "m.json");
  EXPECT_NE(json.find("\"volume_mm3\": null"), std::string::npos) << json;

  WritePlyMesh(dir / "closed.ply", Cube());
  const testing::CliResult closed =
      RunEnto3d({"measure", (dir / "closed.ply").string(), "--json",
                 (dir / "c.json").string()});
  ASSERT_EQ(closed.exit_code, 0) << closed.err;
  EXPECT_NE(ReadFileToString(dir / "c.json").find("\"volume_mm3\": 1.0"),
            std::string::npos);
}

}  // namespace
}  // namespace ento3d
