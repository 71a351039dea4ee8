#include "colmap_bridge/reconstruction_ply.h"

#include "core/error.h"
#include "core/ply_io.h"

namespace ento3d {

bool ReconstructionPlyOptions::Check(std::string* error) const {
  if (!points && !camera_centres) {
    *error =
        "ReconstructionPlyOptions: neither points nor camera centres "
        "selected; the PLY would be empty";
    return false;
  }
  return true;
}

PointCloud ReconstructionToPointCloud(const Reconstruction& reconstruction,
                                      const ReconstructionPlyOptions& options) {
  std::string error;
  Require<OptionError>(options.Check(&error), error);
  PointCloud cloud;
  if (options.points) {
    for (const auto& [id, point] : reconstruction.points3D()) {
      cloud.points.push_back(point.xyz.cast<float>());
      cloud.colors.push_back(point.color);
    }
  }
  if (options.camera_centres) {
    for (const auto& [id, image] : reconstruction.images()) {
      cloud.points.push_back(image.ProjectionCentre().cast<float>());
      cloud.colors.push_back(options.camera_color);
    }
  }
  return cloud;
}

void WriteReconstructionPly(const std::filesystem::path& path,
                            const Reconstruction& reconstruction,
                            const ReconstructionPlyOptions& options) {
  const PointCloud cloud = ReconstructionToPointCloud(reconstruction, options);
  Require(!cloud.empty(), path.string(),
          ": the reconstruction has nothing to write (no points, no images)");
  WritePlyPointCloud(path, cloud);
}

}  // namespace ento3d
