#include "colmap_bridge/colmap_project.h"

#include <fstream>

#include "colmap_bridge/database.h"
#include "colmap_bridge/image_name.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "core/image_io.h"
#include "core/rig_config_io.h"
#include "core/rig_model.h"

namespace fs = std::filesystem;

namespace ento3d {
namespace {

struct ViewFiles {
  const RigView* view = nullptr;
  fs::path image;  // in the specimen's images/
  fs::path mask;   // in the specimen's masks/, or empty
};

fs::path FindWithExtension(const fs::path& dir, const std::string& stem,
                           const std::vector<std::string>& extensions) {
  for (const std::string& ext : extensions) {
    const fs::path candidate = dir / (stem + ext);
    std::error_code ec;
    if (fs::is_regular_file(candidate, ec)) return candidate;
  }
  return fs::path();
}

// Refuses an output folder whose images/ or masks/ would be (or lead into)
// the specimen's own folders: writing there would replace the originals.
void CheckSeparate(const fs::path& output_sub, const fs::path& input_sub) {
  std::error_code ec;
  Require<FileError>(!fs::is_symlink(output_sub, ec), output_sub.string(),
                     ": is a symbolic link; refusing to write through it");
  Require<FileError>(
      fs::weakly_canonical(output_sub, ec) != fs::weakly_canonical(input_sub),
      output_sub.string(),
      ": is the specimen's own folder; choose an --out "
      "folder other than the specimen folder");
}

void CopyFileAtomically(const fs::path& from, const fs::path& to) {
  WriteAtomically(to, [&](const fs::path& temporary) {
    std::error_code ec;
    fs::copy_file(from, temporary, fs::copy_options::overwrite_existing, ec);
    Require<FileError>(!ec, from.string(), ": cannot copy to ", to.string(),
                       " (", ec.message(), ")");
  });
}

void LinkAtomically(const fs::path& target, const fs::path& link) {
  const fs::path relative =
      fs::relative(fs::absolute(target), fs::absolute(link.parent_path()));
  WriteAtomically(link, [&](const fs::path& temporary) {
    std::error_code ec;
    fs::create_symlink(relative, temporary, ec);
    Require<FileError>(!ec, link.string(), ": cannot create a symbolic link (",
                       ec.message(), "); use --copy-images");
  });
}

void WriteMask(const fs::path& from, const fs::path& to) {
  if (from.extension() == ".png") return CopyFileAtomically(from, to);
  WriteImage(to, ReadImage(from, ImageReadMode::kGray));
}

// An image of the project and its mask (empty without masks).
struct ExportFiles {
  fs::path image, mask;
};

// The project's images/, masks/, sparse/0 and database.db for a model whose
// image names are the file names of `files` (same order).
void WriteProject(const Reconstruction& reconstruction,
                  const std::vector<ExportFiles>& files,
                  const fs::path& images_dir, const fs::path& masks_dir,
                  const fs::path& output, const ColmapExportOptions& options,
                  ColmapExportSummary* summary) {
  const bool has_masks = !masks_dir.empty();
  std::error_code ec;
  fs::create_directories(output / "images", ec);
  CheckSeparate(output / "images", images_dir);
  if (has_masks) {
    fs::create_directories(output / "masks", ec);
    CheckSeparate(output / "masks", masks_dir);
  }
  for (const ExportFiles& f : files) {
    const std::string name = f.image.filename().string();
    if (options.copy_images) {
      CopyFileAtomically(f.image, output / "images" / name);
    } else {
      LinkAtomically(f.image, output / "images" / name);
    }
    if (has_masks) {
      WriteMask(f.mask, output / "masks" / (name + ".png"));
      ++summary->num_masks;
    }
  }
  WriteModel(output / "sparse" / "0", reconstruction, options.model_format);
  WriteDatabaseAtomically(output / "database.db", [&](Database& database) {
    for (const auto& [id, camera] : reconstruction.cameras()) {
      database.WriteCamera(camera);
    }
    for (const auto& [id, image] : reconstruction.images()) {
      DatabaseImage row;
      row.image_id = id;
      row.name = image.name;
      row.camera_id = image.camera_id;
      row.prior_rotation = image.cam_from_world.rotation;
      row.prior_position = image.ProjectionCentre();
      database.WriteImage(row);
    }
  });
}

}  // namespace

bool ColmapExportOptions::Check(std::string* error) const {
  if (extensions.empty()) {
    *error = "ColmapExportOptions::extensions is empty";
    return false;
  }
  for (const std::string& ext : extensions) {
    if (ext.size() < 2 || ext[0] != '.' || ext.find('/') != std::string::npos) {
      *error = StrCat("ColmapExportOptions::extensions: \"", ext,
                      "\" is not an extension like \".png\"");
      return false;
    }
  }
  return true;
}

ColmapExportSummary ExportColmapProject(const fs::path& specimen,
                                        const fs::path& output,
                                        const ColmapExportOptions& options) {
  std::string error;
  Require<OptionError>(options.Check(&error), error);
  const RigModel rig(LoadRigConfig(specimen / "rig.yaml"));
  const fs::path images_dir = specimen / "images";
  const fs::path masks_dir = specimen / "masks";
  std::error_code ec;
  Require<FileError>(fs::is_directory(images_dir, ec), images_dir.string(),
                     ": no images folder; stack the views first");
  const bool has_masks = fs::is_directory(masks_dir, ec);

  ColmapExportSummary summary;
  summary.output = output;
  std::vector<ViewFiles> views;
  std::vector<std::string> missing_images, missing_masks;
  for (const RigView& view : rig.views()) {
    ViewFiles files;
    files.view = &view;
    files.image = FindWithExtension(images_dir, view.name, options.extensions);
    if (files.image.empty()) {
      (options.skip_missing_images ? summary.skipped : missing_images)
          .push_back(view.name);
      continue;
    }
    if (has_masks) {
      files.mask = FindWithExtension(masks_dir, view.name, options.extensions);
      if (files.mask.empty()) missing_masks.push_back(view.name);
    }
    views.push_back(files);
  }
  Require<FileError>(missing_images.empty(), images_dir.string(), ": ",
                     missing_images.size(), " of ", rig.views().size(),
                     " views have no image (", ListNames(missing_images),
                     "); add them or pass --skip-missing");
  Require<FileError>(missing_masks.empty(), masks_dir.string(), ": ",
                     missing_masks.size(), " views have an image but no mask (",
                     ListNames(missing_masks),
                     "); colmap needs a mask for every image or none");
  Require<FileError>(!views.empty(), images_dir.string(),
                     ": none of the rig's views has an image");
  const fs::path database_path = output / "database.db";
  Require<FileError>(options.overwrite || !fs::exists(database_path, ec),
                     database_path.string(),
                     ": already exists; pass --overwrite to replace it");

  Reconstruction reconstruction;
  reconstruction.AddCamera(rig.MakeCamera());
  std::vector<ExportFiles> files;
  for (const ViewFiles& view : views) {
    Image image;
    image.image_id = static_cast<image_t>(view.view->index + 1);
    image.name = view.image.filename().string();
    CheckImageName(image.name, images_dir.string());
    image.camera_id = 1;
    image.cam_from_world = rig.CamFromWorld(*view.view);
    reconstruction.AddImage(image);
    files.push_back({view.image, view.mask});
  }
  WriteProject(reconstruction, files, images_dir, has_masks ? masks_dir : "",
               output, options, &summary);
  summary.num_images = views.size();
  return summary;
}

ColmapExportSummary ExportColmapProjectFromModel(
    const Reconstruction& priors, const fs::path& images_dir,
    const fs::path& masks_dir, const fs::path& output,
    const ColmapExportOptions& options) {
  std::string error;
  Require<OptionError>(options.Check(&error), error);
  std::error_code ec;
  Require<FileError>(fs::is_directory(images_dir, ec), images_dir.string(),
                     ": no images folder beside the prior model");
  const bool has_masks = !masks_dir.empty() && fs::is_directory(masks_dir, ec);
  Require<FileError>(!priors.images().empty(), output.string(),
                     ": the prior model has no image");
  ColmapExportSummary summary;
  summary.output = output;
  Reconstruction model;
  for (const auto& [id, camera] : priors.cameras()) model.AddCamera(camera);
  std::vector<ExportFiles> files;
  std::vector<std::string> missing_images, missing_masks;
  for (const auto& [id, prior] : priors.images()) {
    CheckImageName(prior.name, images_dir.string());
    Require<FileError>(prior.name.find('/') == std::string::npos,
                       images_dir.string(), ": image \"", prior.name,
                       "\" of the prior model is in a subfolder; the project "
                       "links images by file name");
    ExportFiles f;
    f.image = images_dir / prior.name;
    if (!fs::is_regular_file(f.image, ec)) {
      (options.skip_missing_images ? summary.skipped : missing_images)
          .push_back(prior.name);
      continue;
    }
    if (has_masks) {
      f.mask = FindWithExtension(
          masks_dir, fs::path(prior.name).stem().string(), options.extensions);
      if (f.mask.empty()) missing_masks.push_back(prior.name);
    }
    Image image;  // the pose only: the priors' own points are not kept
    image.image_id = id;
    image.name = prior.name;
    image.camera_id = prior.camera_id;
    image.cam_from_world = prior.cam_from_world;
    model.AddImage(image);
    files.push_back(f);
  }
  Require<FileError>(missing_images.empty(), images_dir.string(), ": ",
                     missing_images.size(), " of ", priors.images().size(),
                     " images of the prior model are missing (",
                     ListNames(missing_images), ")");
  Require<FileError>(missing_masks.empty(), masks_dir.string(), ": ",
                     missing_masks.size(), " images have no mask (",
                     ListNames(missing_masks),
                     "); colmap needs a mask for every image or none");
  Require<FileError>(!files.empty(), images_dir.string(),
                     ": none of the prior model's images is here");
  Require<FileError>(
      options.overwrite || !fs::exists(output / "database.db", ec),
      (output / "database.db").string(),
      ": already exists; pass --overwrite to replace it");
  WriteProject(model, files, images_dir, has_masks ? masks_dir : "", output,
               options, &summary);
  summary.num_images = files.size();
  return summary;
}

fs::path FindColmapModel(const fs::path& path) {
  std::error_code ec;
  Require<FileError>(fs::is_directory(path, ec), path.string(),
                     ": no such folder");
  for (const fs::path& candidate :
       {path, path / "sparse" / "0", path / "sparse", path / "0"}) {
    if (IsModelFolder(candidate)) return candidate;
  }
  throw FileError(StrCat(path.string(),
                         ": no COLMAP model here (looked in ., sparse/0, "
                         "sparse and 0 for cameras, images and points3D as "
                         ".bin or .txt)"));
}

ColmapImport ImportColmap(const fs::path& path, const fs::path& images_dir) {
  ColmapImport result;
  result.model_folder = FindColmapModel(path);
  result.reconstruction = ReadModel(result.model_folder);
  std::error_code ec;
  if (!images_dir.empty()) {
    result.images_dir = images_dir;
  } else if (result.model_folder != path &&
             fs::is_directory(path / "images", ec)) {
    result.images_dir = path / "images";
  }
  if (!result.images_dir.empty()) {
    CheckImagesExist(result.reconstruction, result.images_dir);
  }
  return result;
}

}  // namespace ento3d
