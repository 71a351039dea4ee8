// Which files are images by name: the formats every step reads (OpenCV's
// imread), by extension in any case.
#pragma once

#include <filesystem>

namespace ento3d {

// .png, .jpg, .jpeg, .tif or .tiff, in any case.
bool HasImageExtension(const std::filesystem::path& path);

}  // namespace ento3d
