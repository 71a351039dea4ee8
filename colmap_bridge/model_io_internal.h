// The two halves of model_io.h (text and binary) and the checked assembly
// they share. Private to colmap_bridge.
#pragma once

#include <filesystem>
#include <string>

#include "core/reconstruction.h"

namespace ento3d {
namespace internal {
Reconstruction ReadModelBinary(const std::filesystem::path& folder);
Reconstruction ReadModelText(const std::filesystem::path& folder);
void WriteModelBinary(const std::filesystem::path& folder,
                      const Reconstruction& reconstruction);
void WriteModelText(const std::filesystem::path& folder,
                    const Reconstruction& reconstruction);
// Adds the parts read from files with checks that name `source` and the
// record; shared by both readers. Throws FormatError.
void AddCameraChecked(Reconstruction* reconstruction, const Camera& camera,
                      const std::string& source);
void AddImageChecked(Reconstruction* reconstruction, const Image& image,
                     const std::string& source);
void AddPoint3DChecked(Reconstruction* reconstruction, point3D_t point3D_id,
                       const Point3D& point, const std::string& source);
// Throws FormatError naming `folder` when Reconstruction::Check fails.
void CheckAssembled(const Reconstruction& reconstruction,
                    const std::filesystem::path& folder);
}  // namespace internal

}  // namespace ento3d
