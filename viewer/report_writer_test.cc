#include "viewer/report_writer.h"

#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/image_io.h"
#include "core/ply_io.h"
#include "core/test_util.h"

namespace fs = std::filesystem;

namespace ento3d {
namespace {

fs::path MakeFolder(const std::string& name) {
  const fs::path dir = testing::FreshTempDir(name);
  for (int k = 0; k < 3; ++k)
    WriteImage(dir / "images" / ("v" + std::to_string(k) + ".png"),
               cv::Mat(24, 32, CV_8UC3, cv::Scalar(40 * k, 90, 200)));
  WriteImage(dir / "raw" / "v0_s00.png",
             cv::Mat(24, 32, CV_8UC3, cv::Scalar(1, 2, 3)));
  WriteImage(dir / "raw" / "v0_s01.png",
             cv::Mat(24, 32, CV_8UC3, cv::Scalar(1, 2, 3)));
  PointCloud cloud;
  for (int i = 0; i < 100; ++i) cloud.points.emplace_back(i * 0.01f, 0.f, 1.f);
  WritePlyPointCloud(dir / "dense" / "fused.ply", cloud);
  WriteFileAtomically(dir / "mesh" / "measurements.json",
                      R"({"units": "mm", "surface_area_mm2": 12.5})");
  WriteFileAtomically(dir / "report" / "eval_cloud.json",
                      R"({"accuracy_mm": 0.02})");
  WriteFileAtomically(dir / "logs" / "run.json",
                      R"({"state": "running", "step": "report", "error": "",
                          "steps": {"densify": {"state": "done", "seconds": 4.5}}})");
  WriteFileAtomically(dir / "sparse" / "rig_refined.json",
                      R"({"largest_change_sigmas": 1.25, "kept_nominal": true,
                          "parameters": [{"name": "pan_axis_tilt_deg.x",
                          "nominal": 0, "estimate": 0.012, "stddev": 0.01,
                          "change_sigmas": 1.2, "kept": 0}]})");
  return dir;
}

TEST(ReportWriter, WritesEverySectionWithWhatTheFolderHas) {
  const fs::path dir = MakeFolder("report_writer_full");
  const fs::path bundle = dir / "viewer.js";
  WriteFileAtomically(bundle, "window.viewerLoaded = '</script>';");
  ReportInputs inputs;
  inputs.cameras_before = {{"v0", {10, 0, 0}, {-1, 0, 0}}};
  inputs.cameras_after = {{"v0", {10.5, 0, 0}, {-1, 0, 0}}};
  inputs.reprojection_errors = {0.2, 0.4, 0.3};
  ReportOptions options;
  options.viewer_js = bundle.string();
  options.max_cloud_points = 10;
  const ReportSummary summary = WriteReport(dir, inputs, options);
  EXPECT_EQ(summary.views, 3);
  EXPECT_EQ(summary.cloud_points, 10u);
  EXPECT_TRUE(summary.viewer);
  EXPECT_FALSE(summary.mesh);
  const std::string html = ReadFileToString(dir / "report" / "index.html");
  for (const char* needle :
       {"id=\"measurements\"", "surface_area_mm2", "id=\"eval-cloud\"",
        "id=\"steps\"", "<td>densify</td><td>done</td><td>4.5</td>",
        "2 focus slices", "moved by 0.5", "3 observations", "median 0.3",
        "id=\"viewer-canvas\"", "\"count\":10", "<\\/script>",
        "id=\"rig-parameters\"", "1.25 standard deviations; not significant",
        "<td>pan_axis_tilt_deg.x</td><td>0</td><td>0.012</td><td>0.01</td>"
        "<td>1.20</td><td>0</td>"})
    EXPECT_NE(html.find(needle), std::string::npos) << needle;
  EXPECT_EQ(html.find("'</script>'"), std::string::npos);
}

TEST(ReportWriter, SaysWhatIsMissing) {
  const fs::path dir = testing::FreshTempDir("report_writer_empty");
  ReportOptions options;
  options.viewer_js = (dir / "no_bundle.js").string();
  const ReportSummary summary = WriteReport(dir, ReportInputs{}, options);
  EXPECT_FALSE(summary.viewer);
  EXPECT_EQ(summary.views, 0);
  const std::string html = ReadFileToString(dir / "report" / "index.html");
  EXPECT_NE(html.find("No images/."), std::string::npos);
  EXPECT_NE(html.find("3D viewer not available"), std::string::npos);
  EXPECT_NE(html.find("No mesh/measurements.json"), std::string::npos);
  options.jpeg_quality = 0;
  EXPECT_THROW(WriteReport(dir, ReportInputs{}, options), OptionError);
}

}  // namespace
}  // namespace ento3d
