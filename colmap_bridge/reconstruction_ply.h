// A reconstruction as a PLY point cloud: its 3D points and, as extra
// vertices, the camera centres, so that poses and structure can be looked
// at together in any viewer (MeshLab, CloudCompare, the report page).
#pragma once

#include <filesystem>
#include <string>

#include "core/point_cloud.h"
#include "core/reconstruction.h"

namespace ento3d {

struct ReconstructionPlyOptions {
  // Include the 3D points (in their own colours).
  bool points = true;
  // Include one vertex per image at its projection centre.
  bool camera_centres = true;
  // Colour of the camera-centre vertices.
  Vector3ub camera_color = Vector3ub(255, 0, 0);

  bool Check(std::string* error) const;
};

// Points first (in id order), then camera centres (in image id order).
PointCloud ReconstructionToPointCloud(
    const Reconstruction& reconstruction,
    const ReconstructionPlyOptions& options = {});

// Written atomically as binary PLY.
void WriteReconstructionPly(const std::filesystem::path& path,
                            const Reconstruction& reconstruction,
                            const ReconstructionPlyOptions& options = {});

}  // namespace ento3d
