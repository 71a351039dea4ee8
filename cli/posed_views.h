// Where a command finds a specimen folder's poses: the refined sparse model,
// the analytic rig poses, or (synthetic folders) the ground truth.
#pragma once

#include <filesystem>
#include <string>

#include "core/reconstruction.h"

namespace ento3d::cli {

// "auto" (sparse/ if present, else the rig), "sparse", "rig" or "truth".
// Throws ento3d::Error naming the missing file.
Reconstruction LoadPoses(const std::filesystem::path& folder,
                         const std::string& source, std::string* used_source);

// The help text listing the sources.
inline constexpr const char* kPoseSourceHelp =
    "Poses: auto (sparse/ if present, else rig.yaml), sparse, rig, or truth "
    "(synthetic folders)";

}  // namespace ento3d::cli
