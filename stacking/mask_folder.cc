#include "stacking/mask_folder.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <sstream>

#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "core/image_files.h"
#include "core/image_io.h"
#include "core/progress.h"
#include "stacking/focus_fusion.h"

namespace fs = std::filesystem;

namespace ento3d {
namespace {}  // namespace

bool MaskFolderOptions::Check(std::string* error) const {
  return mask.Check(error);
}

std::string MaskFolderSummary::Report() const {
  std::ostringstream out;
  out << "mask: " << masked << " of " << views_found << " views masked";
  if (skipped) out << ", " << skipped << " skipped (masks exist; --force)";
  if (failed) out << ", " << failed << " failed";
  out << "\n";
  if (masked) {
    out << "specimen covers " << std::fixed << std::setprecision(1)
        << 100.0 * mean_specimen_fraction << " % of the frame on average; "
        << FormatDuration(total_seconds) << " in all\n";
  }
  for (const std::string& w : warnings) out << "warning: " << w << "\n";
  for (const std::string& e : errors) out << "error: " << e << "\n";
  return out.str();
}

cv::Mat MaskOverlay(const cv::Mat& image, const cv::Mat& mask) {
  cv::Mat overlay = image.clone();
  cv::Mat tint(image.size(), CV_8UC3, cv::Scalar(0, 0, 255));
  cv::Mat blended;
  cv::addWeighted(image, 0.6, tint, 0.4, 0, blended);
  blended.copyTo(overlay, mask == 0);
  cv::Mat edge;
  cv::morphologyEx(mask, edge, cv::MORPH_GRADIENT, cv::Mat());
  overlay.setTo(cv::Scalar(0, 255, 0), edge & mask);
  return overlay;
}

cv::Mat ContactSheet(const std::vector<cv::Mat>& images,
                     const std::vector<std::string>& names, int thumb_width) {
  if (images.empty()) return cv::Mat();
  const int columns = std::min<int>(
      images.size(), std::max(1, static_cast<int>(std::ceil(std::sqrt(
                                     static_cast<double>(images.size()))))));
  const int rows = (static_cast<int>(images.size()) + columns - 1) / columns;
  const int thumb_height =
      std::max(1, thumb_width * images[0].rows / std::max(1, images[0].cols));
  const int label = 18;
  cv::Mat sheet(rows * (thumb_height + label), columns * thumb_width, CV_8UC3,
                cv::Scalar(40, 40, 40));
  for (size_t i = 0; i < images.size(); ++i) {
    const int r = static_cast<int>(i) / columns,
              c = static_cast<int>(i) % columns;
    cv::Mat thumb;
    cv::resize(images[i], thumb, cv::Size(thumb_width, thumb_height), 0, 0,
               cv::INTER_AREA);
    thumb.copyTo(sheet(cv::Rect(c * thumb_width, r * (thumb_height + label),
                                thumb_width, thumb_height)));
    cv::putText(sheet, i < names.size() ? names[i] : "",
                cv::Point(c * thumb_width + 4,
                          r * (thumb_height + label) + thumb_height + 14),
                cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(230, 230, 230), 1,
                cv::LINE_AA);
  }
  return sheet;
}

MaskFolderSummary MaskFolder(const fs::path& folder,
                             const MaskFolderOptions& options) {
  std::string error;
  Require<OptionError>(options.Check(&error), "mask: ", error);
  const auto start = std::chrono::steady_clock::now();
  const fs::path images_dir = folder / "images";
  std::error_code ec;
  Require<FileError>(fs::is_directory(images_dir, ec), images_dir.string(),
                     ": not found; run `ento3d stack` first (or put the "
                     "views' images there)");
  std::vector<fs::path> images;
  for (const auto& entry : fs::directory_iterator(images_dir)) {
    if (entry.is_regular_file() && HasImageExtension(entry.path())) {
      images.push_back(entry.path());
    }
  }
  std::sort(images.begin(), images.end());
  MaskFolderSummary summary;
  if (!options.views.empty()) {
    std::vector<fs::path> chosen;
    for (const std::string& v : options.views) {
      auto it = std::find_if(
          images.begin(), images.end(),
          [&](const fs::path& p) { return p.stem().string() == v; });
      if (it == images.end()) {
        ++summary.failed;
        summary.errors.push_back(v + ": no image in images/");
      } else {
        chosen.push_back(*it);
      }
    }
    images = chosen;
  }
  summary.views_found = static_cast<int>(images.size()) + summary.failed;
  Require<FileError>(!images.empty() || summary.failed, images_dir.string(),
                     ": holds no images");
  cv::Mat empty_shot;
  if (!options.empty_shot.empty()) {
    empty_shot = ReadImage(options.empty_shot, ImageReadMode::kColor);
  }

  std::vector<cv::Mat> thumbs;
  std::vector<std::string> names;
  Progress progress("mask views", static_cast<long>(images.size()));
  for (const fs::path& image_path : images) {
    const std::string name = image_path.stem().string();
    const fs::path mask_path = folder / "masks" / (name + ".png");
    if (!options.force && fs::exists(mask_path, ec)) {
      ++summary.skipped;
      progress.Advance();
      continue;
    }
    try {
      const cv::Mat image = ReadImage(image_path, ImageReadMode::kColor);
      cv::Mat focus;
      const fs::path focus_path = folder / "focus" / (name + "_focus.pfm");
      if (options.use_focus_maps && fs::exists(focus_path, ec)) {
        focus = ReadFloatMap(focus_path);
        if (focus.size() != image.size() || focus.type() != CV_32F) {
          summary.warnings.push_back(
              name + ": " + focus_path.string() +
              " does not match the image (restacked?); measuring focus on "
              "the image instead");
          focus.release();
        }
      }
      cv::Mat clean;
      const fs::path clean_path = folder / "focus" / (name + "_clean.png");
      if (options.use_focus_maps && fs::exists(clean_path, ec)) {
        const cv::Mat quarters = ReadImage(clean_path, ImageReadMode::kGray);
        if (quarters.size() == image.size()) {
          quarters.convertTo(clean, CV_32F, 1.0 / kBackgroundDistanceSteps);
        } else {
          summary.warnings.push_back(
              name + ": " + clean_path.string() +
              " does not match the image (restacked?); masking without it");
        }
      }
      cv::Mat slice_map;
      const fs::path index_path = folder / "focus" / (name + "_index.png");
      if (options.use_focus_maps && fs::exists(index_path, ec)) {
        const cv::Mat index = ReadImage(index_path, ImageReadMode::kUnchanged);
        if (index.size() == image.size() && index.channels() == 1) {
          index.convertTo(slice_map, CV_32F);
        } else {
          summary.warnings.push_back(
              name + ": " + index_path.string() +
              " does not match the image (restacked?); masking without it");
        }
      }
      const MaskResult result = ComputeSpecimenMask(
          image, focus, empty_shot, options.mask, clean, slice_map);
      WriteImage(mask_path, result.mask);
      WriteImage(
          folder / "masks_colmap" / (image_path.filename().string() + ".png"),
          result.mask);
      if (options.overlays) {
        const cv::Mat overlay = MaskOverlay(image, result.mask);
        WriteImage(folder / "report" / "masks" / (name + ".png"), overlay);
        cv::Mat thumb;
        cv::resize(overlay, thumb,
                   cv::Size(320, std::max(1, 320 * image.rows / image.cols)), 0,
                   0, cv::INTER_AREA);
        thumbs.push_back(thumb);
        names.push_back(name);
      }
      if (result.specimen_fraction > 0.6) {
        summary.warnings.push_back(
            StrCat(name, ": the specimen covers ",
                   static_cast<int>(100 * result.specimen_fraction),
                   " % of the frame; is the background uniform?"));
      }
      ++summary.masked;
      summary.mean_specimen_fraction += result.specimen_fraction;
    } catch (const Error& e) {
      ++summary.failed;
      summary.errors.push_back(name + ": " + e.what());
    }
    progress.Advance();
  }
  progress.Finish();
  if (summary.masked) summary.mean_specimen_fraction /= summary.masked;
  if (!thumbs.empty()) {
    WriteImage(folder / "report" / "masks_contact_sheet.png",
               ContactSheet(thumbs, names, 320));
  }
  summary.total_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
          .count();
  return summary;
}

}  // namespace ento3d
