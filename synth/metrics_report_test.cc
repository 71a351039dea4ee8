#include "synth/metrics_report.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/test_meshes.h"

namespace ento3d {
namespace {

TEST(MetricsReport, CloudJsonAndTableCarryTheNumbers) {
  TriangleMesh mesh = testing::MakeCube(1.0, {0, 0, 0}, 1);
  mesh.Append(testing::MakeCube(1.0, {3, 0, 0}, 3));
  CloudMetricsOptions options;
  options.thresholds_mm = {0.05, 0.1};
  options.sampling.samples_per_mm2 = 500;
  PointCloud cloud;
  cloud.points = SampleSurface(testing::MakeCube(1.0), options.sampling).points;
  const CloudMetrics m = EvaluateCloud(cloud, mesh, options);
  const nlohmann::json j =
      nlohmann::json::parse(CloudMetricsJson(m, "cloud.ply", "truth"));
  EXPECT_EQ(j["metric"], "cloud");
  EXPECT_EQ(j["units"], "mm");
  EXPECT_EQ(j["points"], cloud.size());
  ASSERT_EQ(j["parts"].size(), 4u);
  EXPECT_EQ(j["parts"][2]["name"], "antennae");
  // No cloud point on the antennae: undefined statistics become null.
  EXPECT_TRUE(j["parts"][2]["accuracy"]["mean"].is_null());
  EXPECT_DOUBLE_EQ(j["parts"][1]["thresholds"][1]["completeness"].get<double>(),
                   m.parts[1].scores[1].completeness);
  const std::string table = CloudMetricsTable(m);
  EXPECT_NE(table.find("antennae"), std::string::npos);
  EXPECT_NE(table.find("thin"), std::string::npos);
}

TEST(MetricsReport, MeshAndPoseJsonParse) {
  MeshMetricsOptions options;
  options.sampling.samples_per_mm2 = 200;
  const MeshMetrics m =
      EvaluateMesh(testing::MakeCube(1.1), testing::MakeCube(1.0), options);
  const nlohmann::json j =
      nlohmann::json::parse(MeshMetricsJson(m, "mesh.ply", "truth"));
  EXPECT_EQ(j["metric"], "mesh");
  EXPECT_DOUBLE_EQ(j["chamfer_mm"].get<double>(), m.chamfer_mm);
  EXPECT_TRUE(j["estimate_topology"]["watertight"].get<bool>());
  EXPECT_NE(MeshMetricsTable(m).find("hausdorff"), std::string::npos);
  PoseMetrics poses;
  poses.images.push_back({"v0.png", 1.5, 0.25, 0.5, 10});
  poses.rotation_deg = Summarize(std::vector<double>{1.5});
  const nlohmann::json p =
      nlohmann::json::parse(PoseMetricsJson(poses, "est.json", "truth"));
  EXPECT_DOUBLE_EQ(p["images"][0]["rotation_deg"].get<double>(), 1.5);
  EXPECT_DOUBLE_EQ(p["rotation_deg"]["max"].get<double>(), 1.5);
  EXPECT_NE(PoseMetricsTable(poses, true).find("v0.png"), std::string::npos);
}

}  // namespace
}  // namespace ento3d
