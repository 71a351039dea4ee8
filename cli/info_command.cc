// ento3d info: what a file holds (point cloud, mesh, image, float map).
#include <cstdio>
#include <filesystem>
#include <limits>
#include <memory>

#include "cli/commands.h"
#include "core/error.h"
#include "core/image_io.h"
#include "core/ply_io.h"

namespace fs = std::filesystem;

namespace ento3d::cli {
namespace {

void PrintBounds(const std::vector<Eigen::Vector3f>& points) {
  if (points.empty()) return;
  Eigen::Vector3f lo =
      Eigen::Vector3f::Constant(std::numeric_limits<float>::max());
  Eigen::Vector3f hi = -lo;
  for (const Eigen::Vector3f& p : points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const Eigen::Vector3f size = hi - lo;
  std::printf(
      "bounds    [%.4f, %.4f] x [%.4f, %.4f] x [%.4f, %.4f] mm (%.4f x %.4f x "
      "%.4f)\n",
      lo.x(), hi.x(), lo.y(), hi.y(), lo.z(), hi.z(), size.x(), size.y(),
      size.z());
}

void RunInfo(const std::string& path_text) {
  const fs::path path(path_text);
  const std::string ext = path.extension().string();
  if (ext == ".ply") {
    const TriangleMesh mesh = ReadPlyMesh(path);
    std::printf("%s: PLY, %zu vertices, %zu triangles%s%s\n", path.c_str(),
                mesh.vertices.size(), mesh.faces.size(),
                mesh.normals.empty() ? "" : ", normals",
                mesh.colors.empty() ? "" : ", colours");
    PrintBounds(mesh.vertices);
    if (!mesh.faces.empty())
      std::printf("area      %.4f mm^2\n", mesh.SurfaceArea());
  } else if (ext == ".pfm") {
    const cv::Mat map = ReadFloatMap(path);
    double lo = 0, hi = 0;
    cv::minMaxLoc(map.reshape(1), &lo, &hi);
    std::printf("%s: float map %dx%d, %d channel(s), values in [%g, %g]\n",
                path.c_str(), map.cols, map.rows, map.channels(), lo, hi);
  } else {
    const cv::Mat image = ReadImage(path, ImageReadMode::kUnchanged);
    std::printf("%s: image %dx%d, %d channel(s), %d bits\n", path.c_str(),
                image.cols, image.rows, image.channels(),
                image.depth() <= CV_8S ? 8 : 16);
  }
}

}  // namespace

void AddInfoCommand(CLI::App& app) {
  auto path = std::make_shared<std::string>();
  CLI::App* cmd = app.add_subcommand(
      "info",
      "Describe a file: a PLY cloud or mesh, an image, or a PFM float map");
  cmd->add_option("file", *path, "The file to describe")->required();
  cmd->callback([path] { RunInfo(*path); });
}

}  // namespace ento3d::cli
