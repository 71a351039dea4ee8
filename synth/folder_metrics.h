// Folders of per-view images or masks scored against the truth folder of a
// synthetic specimen: files are matched by name (the same relative path,
// or the same name with another image extension), scored in parallel and
// summarised. Missing estimates are listed, not fatal.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "synth/image_metrics.h"
#include "synth/mask_metrics.h"
#include "synth/metric_stats.h"

namespace ento3d {

struct NamedImageScores {
  std::string name;  // relative to the truth folder
  ImageScores scores;
};

struct ImageFolderMetrics {
  std::vector<NamedImageScores> images;  // matched images, by name
  std::vector<std::string> missing;      // truths without an estimate
  ErrorStats psnr_db;   // over images (identical ones, at infinity, left out)
  ErrorStats ssim;      // over images
  bool masked = false;  // scored inside the true masks only
};

// Scores every image of `truth_images` against its namesake in
// `estimate_dir`; inside the true mask of the same name in `truth_masks`
// unless that is empty. Throws FileError when a folder is missing or no
// image matches, FormatError naming the file that cannot be decoded.
ImageFolderMetrics EvaluateImageFolder(
    const std::filesystem::path& estimate_dir,
    const std::filesystem::path& truth_images,
    const std::filesystem::path& truth_masks,
    const ImageMetricsOptions& options);

struct NamedMaskScores {
  std::string name;
  MaskScores scores;
};

struct MaskFolderMetrics {
  std::vector<NamedMaskScores> masks;  // matched masks, by name
  std::vector<std::string> missing;    // truths without an estimate
  MaskScores pooled;                   // from the counts of all masks
  ErrorStats iou;                      // over masks
  ErrorStats boundary_f;               // over masks
};

// Scores every mask of `truth_masks` against its namesake in
// `estimate_dir`, with the label image of that name in `truth_labels` for
// the per-part recall (skipped when `truth_labels` is empty or lacks it).
MaskFolderMetrics EvaluateMaskFolder(const std::filesystem::path& estimate_dir,
                                     const std::filesystem::path& truth_masks,
                                     const std::filesystem::path& truth_labels,
                                     const MaskMetricsOptions& options);

}  // namespace ento3d
