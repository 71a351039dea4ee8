// ento3d sfm IMAGES_DIR --out DIR: uncalibrated structure from motion of a
// hand-held or drone sequence (sfm/sequence_sfm.h). Writes each
// reconstructed part as a COLMAP model (colmap_bridge) and a PLY of its
// points and camera centres. This file only wires the two.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "cli/commands.h"
#include "cli/option_flags.h"
#include "colmap_bridge/model_io.h"
#include "colmap_bridge/reconstruction_ply.h"
#include "core/error.h"
#include "core/image_files.h"
#include "core/image_io.h"
#include "sfm/exif_focal.h"
#include "sfm/feature_detection.h"
#include "sfm/model_picture.h"
#include "sfm/sequence_sfm.h"

namespace fs = std::filesystem;

namespace ento3d::cli {
namespace {

struct SfmCommandOptions {
  std::string images;   // folder of the sequence's images
  std::string out;      // output folder
  std::string camera;   // COLMAP model folder whose first camera starts
  double focal_px = 0;  // starting focal length (0: EXIF, a guess or --camera)
  bool text = false;    // text models instead of binary
  bool fix_intrinsics = false;
  SequenceSfmOptions sfm;
};

std::vector<fs::path> ListImages(const fs::path& folder) {
  Require<FileError>(fs::is_directory(folder), "image folder ", folder.string(),
                     " does not exist or is not a folder");
  std::vector<fs::path> images;
  for (const auto& entry : fs::directory_iterator(folder)) {
    if (!entry.is_regular_file()) continue;
    std::string ext = entry.path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
    if (HasImageExtension(entry.path()) || ext == ".bmp")
      images.push_back(entry.path());
  }
  std::sort(images.begin(), images.end());
  // A dataset laid out as FOLDER/images/: say where the photos are.
  const std::string hint = images.empty() && fs::is_directory(folder / "images")
                               ? "; its images/ folder may hold them: give " +
                                     (folder / "images").string()
                               : "";
  Require(images.size() >= 2, "structure from motion needs at least 2 images; ",
          folder.string(), " holds ", images.size(), " (png, jpg, tif or bmp)",
          hint);
  return images;
}

void RunSfm(SfmCommandOptions options) {
  const fs::path folder(options.images);
  const std::vector<fs::path> images = ListImages(folder);
  options.sfm.sfm.refine_focal_length = !options.fix_intrinsics;
  options.sfm.sfm.refine_extra_params = !options.fix_intrinsics;
  std::unique_ptr<Camera> camera;
  if (!options.camera.empty()) {
    const Reconstruction model = ReadModel(options.camera);
    Require<FormatError>(!model.cameras().empty(), "model ", options.camera,
                         " has no camera");
    camera = std::make_unique<Camera>(model.cameras().begin()->second);
  } else {
    const cv::Mat first = ReadImage(images.front(), ImageReadMode::kGray);
    double focal_px = options.focal_px;
    if (focal_px <= 0) {
      // The camera's own record before a guess from the image size.
      const std::optional<ExifFocal> exif =
          ReadExifFocal(images.front(), first.cols, first.rows);
      if (exif) {
        focal_px = exif->focal_px;
        std::fprintf(stderr,
                     "sfm: starting focal length %.1f px from the EXIF of %s "
                     "(%s, %.2f mm)\n",
                     focal_px, images.front().filename().c_str(),
                     exif->source.c_str(), exif->focal_mm);
      } else {
        std::fprintf(stderr,
                     "sfm: %s states no focal length (EXIF); starting from "
                     "%.1f x the larger image side\n",
                     images.front().filename().c_str(),
                     options.sfm.focal_guess_factor);
      }
    }
    if (focal_px > 0)
      camera = std::make_unique<Camera>(Camera::FromFocalLength(
          CameraModelId::kSimpleRadial, focal_px, first.cols, first.rows));
  }
  const SequenceSfmSummary summary =
      RunSequenceSfm(images, folder, camera.get(), options.sfm);

  const fs::path out(options.out);
  const ModelFormat format =
      options.text ? ModelFormat::kText : ModelFormat::kBinary;
  std::printf(
      "%zu images, %zu key images, %ld features, %d/%d pairs "
      "verified (%ld matches), %ld tracks\n",
      images.size(), summary.key_images.size(), summary.features,
      summary.verified_pairs, summary.tried_pairs, summary.verified_matches,
      summary.sfm.tracks);
  for (const SfmPart& part : summary.sfm.parts) {
    Reconstruction reconstruction = part.reconstruction;
    const double error = reconstruction.UpdateReprojectionErrors();
    const fs::path model = out / "sparse" / part.name;
    WriteModel(model, reconstruction, format);
    const fs::path ply = out / "sparse" / (part.name + ".ply");
    WriteReconstructionPly(ply, reconstruction);
    // A picture of the cloud and cameras, to check the part at a glance.
    const fs::path picture = out / "sparse" / (part.name + ".png");
    WriteImage(picture, RenderModelPicture(reconstruction, part.name));
    std::printf(
        "part %s: %zu images (%s .. %s), %zu points, %.3f px mean "
        "reprojection error -> %s, %s, %s\n",
        part.name.c_str(), reconstruction.images().size(),
        part.first_image.c_str(), part.last_image.c_str(),
        reconstruction.points3D().size(), error, model.string().c_str(),
        ply.string().c_str(), picture.string().c_str());
  }
  for (const std::string& name : summary.duplicate_images)
    std::printf("duplicate (skipped): %s\n", name.c_str());
  if (!summary.sfm.unregistered.empty()) {
    std::printf("not registered (%zu):", summary.sfm.unregistered.size());
    for (const std::string& name : summary.sfm.unregistered)
      std::printf(" %s", name.c_str());
    std::printf("\n");
  }
  std::printf("time: features %.1f s, matching %.1f s, sfm %.1f s\n",
              summary.feature_seconds, summary.matching_seconds,
              summary.sfm_seconds);
  Require(!summary.sfm.parts.empty(),
          "no part of the sequence could be reconstructed (no image pair "
          "with enough verified matches and parallax); try --detector sift, "
          "more --max-features or a wider --match-window");
}

}  // namespace

void AddSfmCommand(CLI::App& app) {
  auto options = std::make_shared<SfmCommandOptions>();
  SequenceSfmOptions& s = options->sfm;
  CLI::App* cmd = app.add_subcommand(
      "sfm",
      "Uncalibrated structure from motion of an image sequence (hand-held, "
      "drone): features, matching of nearby images, image-queue incremental "
      "SfM with local and global bundle adjustment -> OUT/sparse/<part>/");
  cmd->add_option("images", options->images,
                  "Folder of the sequence's images (sorted by name)")
      ->required();
  cmd->add_option("--out", options->out, "Output folder")->required();
  cmd->add_option("--camera", options->camera,
                  "COLMAP model folder whose first camera gives the starting "
                  "intrinsics (e.g. from `ento3d import middlebury`)");
  cmd->add_option("--focal", options->focal_px,
                  "Starting focal length in pixels (default: from the first "
                  "image's EXIF, else 1.2 x the larger image side)");
  cmd->add_flag("--fix-intrinsics", options->fix_intrinsics,
                "Hold focal length and distortion instead of refining them");
  // Bare flags (the docs pass them without a value) and flags that set
  // several fields; every other field of SequenceSfmOptions is a declared
  // flag (sfm/sequence_sfm.h DescribeOptions).
  cmd->add_flag("--hog", s.features.add_hog,
                "Append HOG descriptors (mixed features)");
  cmd->add_flag("--root-sift", s.features.root_sift,
                "RootSIFT descriptors (square roots of L1-normalised "
                "histograms, as COLMAP) instead of L2-normalised ones");
  cmd->add_flag("--klt", s.track_consecutive,
                "Match consecutive images by KLT tracking (video-like "
                "sequences with small motion)");
  cmd->add_flag("--blocks", s.block_match_consecutive,
                "Match consecutive images by block matching (SAD of zero-mean "
                "blocks around the keypoints, short baselines) instead of "
                "descriptors; not with --klt");
  cmd->add_flag("--close-loop", s.pairs.close_loop,
                "Also match the last images with the first (rings)");
  cmd->add_flag("--quadratic-overlap,!--no-quadratic-overlap",
                s.pairs.quadratic_overlap,
                "Also match each image with those 2^k after it beyond the "
                "window (16, 32, 64, ...), as COLMAP's sequential matcher")
      ->capture_default_str();
  cmd->add_flag("--key-images", s.select_key_images,
                "Select key images first (dense sequences)");
  AddOptionFlags(
      cmd, &s, "Structure from motion",
      {"hog", "root-sift", "klt", "blocks", "close-loop", "quadratic-overlap",
       "key-images", "refine-focal-length", "refine-extra-params"});
  cmd->add_flag("--text", options->text, "Write text models (default: binary)");
  cmd->callback([options] { RunSfm(*options); });
}

}  // namespace ento3d::cli
