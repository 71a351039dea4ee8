// `ento3d mask FOLDER`: images/NAME.png -> masks/NAME.png (255 specimen, 0
// background), masks_colmap/NAME.png.png (the name COLMAP's
// ImageReader.mask_path looks up for image NAME.png; black = ignore),
// report/masks/NAME.png (the mask's outline and tint over the view, for a
// person to check) and report/masks_contact_sheet.png. Uses the stacking's
// focus/NAME_focus.pfm, focus/NAME_clean.png and focus/NAME_index.png (the
// slice map) when present. A view that fails
// is reported alone; existing masks are kept unless forced.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "stacking/specimen_mask.h"

namespace ento3d {

struct MaskFolderOptions {
  MaskOptions mask;
  // A photograph of the empty background (same camera settings), or empty.
  std::filesystem::path empty_shot;
  // Use focus/NAME_focus.pfm, focus/NAME_clean.png and focus/NAME_index.png
  // from `ento3d stack` when they exist.
  bool use_focus_maps = true;
  // Write report/masks/ overlays and the contact sheet.
  bool overlays = true;
  // Replace existing masks (atomically).
  bool force = false;
  // Only these views (empty: every image in images/).
  std::vector<std::string> views;

  bool Check(std::string* error) const;
};

struct MaskFolderSummary {
  int views_found = 0;
  int masked = 0;
  int skipped = 0;  // masks existed (no --force)
  int failed = 0;
  double mean_specimen_fraction = 0;  // over the masked views
  double total_seconds = 0;
  std::vector<std::string> errors;
  std::vector<std::string> warnings;

  std::string Report() const;
};

MaskFolderSummary MaskFolder(const std::filesystem::path& folder,
                             const MaskFolderOptions& options);

// The mask's outline (1 px, green) and a red tint of the background over
// the image: what a person checks.
cv::Mat MaskOverlay(const cv::Mat& image, const cv::Mat& mask);

// Thumbnails in a grid with their names; empty input gives an empty Mat.
cv::Mat ContactSheet(const std::vector<cv::Mat>& images,
                     const std::vector<std::string>& names, int thumb_width);

}  // namespace ento3d
