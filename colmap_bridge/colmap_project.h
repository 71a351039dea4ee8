// A COLMAP project folder, as `ento3d export colmap` writes it and the
// COLMAP GUI opens it:
//   database.db   the rig's camera, and one image per view with its rig
//                 pose as prior (no features yet)
//   images/       the specimen's images (relative symlinks, or copies)
//   masks/        one mask per image named "<image name>.png", as colmap's
//                 ImageReader.mask_path expects (0 = ignore)
//   sparse/0/     the rig poses as a model without points
// and the reverse: any COLMAP project or model folder read back into a
// Reconstruction.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "colmap_bridge/model_io.h"
#include "core/reconstruction.h"

namespace ento3d {

struct ColmapExportOptions {
  // Format of sparse/0.
  ModelFormat model_format = ModelFormat::kBinary;
  // Copy the images instead of linking them (links are relative, so the
  // specimen folder can move as a whole).
  bool copy_images = false;
  // Extensions tried, in order, for each view's image and mask.
  std::vector<std::string> extensions = {".png", ".jpg", ".jpeg", ".tif",
                                         ".tiff"};
  // Leave out views that have no image instead of failing.
  bool skip_missing_images = false;
  // Replace a database.db that is already in the output folder.
  bool overwrite = false;

  bool Check(std::string* error) const;
};

struct ColmapExportSummary {
  std::filesystem::path output;      // the project folder
  size_t num_images = 0;             // views written
  size_t num_masks = 0;              // masks written (0 without masks/)
  std::vector<std::string> skipped;  // views without an image
};

// Writes the project for a specimen folder (rig.yaml, images/, optional
// masks/) into `output` (by default FOLDER/colmap). Nothing is written
// outside `output`, and each file is written atomically. Throws FileError
// for missing inputs (naming the views), OptionError for a bad rig.yaml.
ColmapExportSummary ExportColmapProject(const std::filesystem::path& specimen,
                                        const std::filesystem::path& output,
                                        const ColmapExportOptions& options);

// The same project for a folder without a rig: the cameras and poses of
// `priors` (e.g. `ento3d import middlebury`'s model; its points are dropped)
// with images/ linked from `images_dir` by image name and, when `masks_dir`
// is a folder, one mask per image ("<stem>.<ext>" there). Image and camera
// ids are kept. Throws FileError naming missing images or masks.
ColmapExportSummary ExportColmapProjectFromModel(
    const Reconstruction& priors, const std::filesystem::path& images_dir,
    const std::filesystem::path& masks_dir, const std::filesystem::path& output,
    const ColmapExportOptions& options);

// The model folder inside a project: `path` itself when it is a model,
// else path/sparse/0, path/sparse, path/0. Throws FileError naming what was
// tried.
std::filesystem::path FindColmapModel(const std::filesystem::path& path);

struct ColmapImport {
  Reconstruction reconstruction;
  std::filesystem::path model_folder;
  std::filesystem::path images_dir;  // empty when none was found or given
};

// Reads a project or model folder. The images are checked against
// `images_dir` when given, else against the project's images/ when there is
// one; missing images are a FileError naming them.
ColmapImport ImportColmap(const std::filesystem::path& path,
                          const std::filesystem::path& images_dir = {});

}  // namespace ento3d
