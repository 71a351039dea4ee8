#include "cli/posed_views.h"

#include "colmap_bridge/model_io.h"
#include "core/error.h"
#include "core/rig_config_io.h"
#include "core/rig_model.h"
#include "synth/truth_io.h"

namespace fs = std::filesystem;

namespace ento3d::cli {

Reconstruction LoadPoses(const fs::path& folder, const std::string& source,
                         std::string* used_source) {
  std::error_code ec;
  std::string chosen = source;
  if (chosen == "auto")
    chosen = fs::exists(folder / "sparse", ec) ? "sparse" : "rig";
  *used_source = chosen;
  if (chosen == "rig") {
    const RigModel rig(LoadRigConfig(folder / "rig.yaml"));
    return rig.MakeReconstruction(rig.config().acquisition.reference_slice);
  }
  if (chosen == "truth") return ReadPosesJson(folder / "truth" / "poses.json");
  if (chosen == "sparse") {
    // The refined model: sparse/ itself or COLMAP's sparse/0.
    for (const fs::path& model : {folder / "sparse", folder / "sparse" / "0"})
      if (IsModelFolder(model)) return ReadModel(model);
    throw FileError(
        StrCat(folder.string(),
               "/sparse: no COLMAP model (cameras, images, "
               "points3D); run `ento3d refine` or use --poses rig"));
  }
  throw OptionError(
      StrCat("--poses ", source, ": unknown pose source; ", kPoseSourceHelp));
}

}  // namespace ento3d::cli
