// ento3d densify: DAISY multi-view stereo over a specimen folder's views.
#include <cstdio>
#include <filesystem>
#include <memory>

#include <opencv2/imgproc.hpp>

#include "cli/commands.h"
#include "cli/option_flags.h"
#include "cli/posed_views.h"
#include "colmap_bridge/model_io.h"
#include "core/error.h"
#include "core/image_io.h"
#include "core/logging.h"
#include "daisy_mvs/daisy_mvs.h"

namespace fs = std::filesystem;

namespace ento3d::cli {
namespace {

struct DensifyCommandOptions {
  std::string folder;
  std::string poses = "auto";
  std::string out;  // default FOLDER/dense
  bool no_masks = false;
  std::string part;    // "K/N": match only the K-th of N view ranges
  bool fresh = false;  // match every view again, ignoring stored maps
  DaisyMvsOptions mvs;
};

// "K/N" (1 <= K <= N) as the K-th of N contiguous ranges of `num_views`:
// neighbouring views share descriptors, so contiguous ranges compute fewer.
void ParsePart(const std::string& text, int num_views, DaisyMvsRun* run) {
  int k = 0, n = 0;
  char tail = 0;
  Require<OptionError>(
      std::sscanf(text.c_str(), "%d/%d%c", &k, &n, &tail) == 2 && n >= 1 &&
          k >= 1 && k <= n,
      "--part ", text, ": give K/N with 1 <= K <= N, e.g. 2/4");
  run->first_view = static_cast<int>(static_cast<long>(k - 1) * num_views / n);
  run->end_view = static_cast<int>(static_cast<long>(k) * num_views / n);
}

std::vector<MvsView> LoadViews(const fs::path& folder,
                               const Reconstruction& poses, bool use_masks) {
  std::vector<MvsView> views;
  for (const auto& [id, image] : poses.images()) {
    const fs::path path = folder / "images" / image.name;
    std::error_code ec;
    if (!fs::exists(path, ec)) {
      LogWarning(path.string(), ": missing, view skipped");
      continue;
    }
    MvsView view;
    view.image_id = id;
    view.name = fs::path(image.name).stem().string();
    view.image_name = image.name;
    view.camera = poses.camera(image.camera_id);
    view.cam_from_world = image.cam_from_world;
    view.color = ReadImage(path, ImageReadMode::kColor);
    cv::cvtColor(view.color, view.gray, cv::COLOR_BGR2GRAY);
    Require<FormatError>(view.gray.cols == view.camera.width &&
                             view.gray.rows == view.camera.height,
                         path.string(), ": image is ", view.gray.cols, "x",
                         view.gray.rows, " but its camera is ",
                         view.camera.width, "x", view.camera.height);
    const fs::path mask_path = folder / "masks" / (view.name + ".png");
    if (use_masks && fs::exists(mask_path, ec)) {
      view.mask = ReadImage(mask_path, ImageReadMode::kGray);
      Require<FormatError>(view.mask.size() == view.gray.size(),
                           mask_path.string(),
                           ": mask size differs from its image");
    } else if (use_masks) {
      LogWarning(mask_path.string(), ": no mask, the whole view is matched");
    }
    views.push_back(std::move(view));
  }
  return views;
}

// Completes `out` as a COLMAP dense workspace beside the maps that
// WriteDaisyMvsResult wrote: sparse/ (the poses used) and images/ (a link
// to the specimen's images), so `colmap stereo_fusion --workspace_path OUT
// --input_type geometric` fuses our depth maps as a second opinion.
void WriteColmapWorkspaceModel(const fs::path& folder,
                               const Reconstruction& poses,
                               const fs::path& out) {
  WriteModel(out / "sparse", poses, ModelFormat::kBinary);
  std::error_code ec;
  const fs::path images = out / "images";
  if (!fs::exists(images, ec))
    fs::create_directory_symlink(fs::absolute(folder / "images"), images, ec);
  if (ec)
    LogWarning(images.string(), ": could not link the images: ", ec.message());
  // COLMAP finds overlapping views through shared sparse points only.
  if (poses.points3D().empty()) {
    LogInfo(
        "COLMAP workspace: the poses have no sparse points; give `colmap "
        "stereo_fusion` --StereoFusion.min_num_pixels 1");
  }
}

void RunDensify(const DensifyCommandOptions& options) {
  // Before the views are read: the flags' and rig.yaml's values.
  std::string error;
  Require<OptionError>(options.mvs.Check(&error), "densify: ", error);
  const fs::path folder(options.folder);
  std::string source;
  const Reconstruction poses = LoadPoses(folder, options.poses, &source);
  std::vector<MvsView> views = LoadViews(folder, poses, !options.no_masks);
  Require<FileError>(!views.empty(), (folder / "images").string(),
                     ": no posed views found");
  LogInfo("densify: ", views.size(), " views, poses from ", source);
  std::vector<Eigen::Vector3d> sparse_points;
  for (const auto& [id, point] : poses.points3D())
    sparse_points.push_back(point.xyz);
  const fs::path out =
      options.out.empty() ? folder / "dense" : fs::path(options.out);
  // Each view's depth is kept in OUT/views: a killed run resumes there, and
  // the parts of a split run meet there.
  const ViewDepthStore store(out / "views");
  DaisyMvsRun run;
  run.store = &store;
  run.fresh = options.fresh;
  if (!options.part.empty())
    ParsePart(options.part, static_cast<int>(views.size()), &run);
  const DaisyMvsResult result =
      RunDaisyMvs(views, options.mvs, sparse_points, run);
  if (result.summary.partial) {
    std::printf("%s", result.summary.Report().c_str());
    std::printf(
        "part %s: views %d to %d of %zu stored in %s; `ento3d densify` "
        "without --part fuses them once every part is done\n",
        options.part.c_str(), run.first_view + 1, run.end_view, views.size(),
        store.folder().c_str());
    return;
  }
  WriteDaisyMvsResult(result, views, out);
  WriteColmapWorkspaceModel(folder, poses, out);
  std::printf("%s", result.summary.Report().c_str());
  std::printf(
      "wrote %s (cloud) and per-view depth, confidence and normal maps\n",
      (out / "fused.ply").c_str());
}

}  // namespace

void AddDensifyCommand(CLI::App& app) {
  auto options = std::make_shared<DensifyCommandOptions>();
  CLI::App* cmd =
      app.add_subcommand("densify",
                         "Dense point cloud by DAISY multi-view stereo -> "
                         "dense/ (depth maps, fused.ply)");
  cmd->add_option("folder", options->folder,
                  "Specimen folder with images/ (and masks/)")
      ->required();
  cmd->add_option("--poses", options->poses, kPoseSourceHelp);
  cmd->add_option("--out", options->out,
                  "Output folder (default FOLDER/dense)");
  cmd->add_flag("--no-masks", options->no_masks,
                "Ignore masks/ and match whole views");
  cmd->add_option("--part", options->part,
                  "K/N: match only the K-th of N view ranges and store their "
                  "depth maps in OUT/views, without fusing (for a split over "
                  "several processes or Slurm array tasks); a run without "
                  "--part then fuses from the stored maps");
  cmd->add_flag("--fresh", options->fresh,
                "Match every view again instead of reusing the current depth "
                "maps stored in OUT/views");
  DaisyMvsOptions& m = options->mvs;
  // The flags below convert: --daisy-radius also turns the automatic radius
  // off, --shading-sigma left out lets a rig folder turn the camera lamp's
  // on, and the --no-* flags turn a setting off.
  AddOptionFlags(
      cmd, &m, "Matching options",
      {"daisy-radius", "auto-daisy-radius", "shading-sigma", "camera-lamp",
       "mask-descriptor-histograms", "cross-view-average"});
  cmd->add_option("--daisy-radius", m.daisy.radius,
                  "DAISY descriptor radius in pixels (default: 8 at the "
                  "rig's 2736 px width, scaled to the image width, at least "
                  "4; the paper's is 15)")
      ->each([mvs = &m](const std::string&) { mvs->auto_daisy_radius = false; })
      ->group("Matching options (daisy)");
  CLI::Option* shading_sigma =
      cmd->add_option(
             "--shading-sigma", m.shading_removal_sigma,
             "Divide images by their blur of this sigma before the "
             "descriptors (0 = off; default: in a rig folder, whose lamp "
             "moves with the camera, 4 at 1600 px scaled to the image width, "
             "else 0)")
          ->group("Matching options");
  cmd->add_flag("!--no-histogram-mask", m.mask_descriptor_histograms,
                "Compare all descriptor histograms, also those on the "
                "background around thin parts")
      ->group("Matching options");
  cmd->add_flag("!--no-cross-view-average", m.cross_view_average,
                "Keep each view's own depths instead of the median of them "
                "and the agreeing depths of other views")
      ->group("Matching options");
  cmd->callback([options, shading_sigma] {
    std::error_code ec;
    if (shading_sigma->count() == 0 &&
        fs::exists(fs::path(options->folder) / "rig.yaml", ec)) {
      options->mvs.camera_lamp = true;
      LogInfo(
          "densify: rig folder (lamp on the camera arm): shading removed "
          "before the descriptors");
    }
    RunDensify(*options);
  });
}

}  // namespace ento3d::cli
