#include "synth/folder_metrics.h"

#include <algorithm>
#include <cmath>
#include <exception>

#include "core/error.h"
#include "core/image_io.h"

namespace fs = std::filesystem;

namespace ento3d {
namespace {

const char* const kImageExtensions[] = {".png", ".jpg",  ".jpeg",
                                        ".tif", ".tiff", ".bmp"};

bool IsImageFile(const fs::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
  return std::find(std::begin(kImageExtensions), std::end(kImageExtensions),
                   ext) != std::end(kImageExtensions);
}

// Relative paths of the image files under `dir`, sorted.
std::vector<fs::path> ListImages(const fs::path& dir) {
  std::error_code ec;
  Require<FileError>(fs::is_directory(dir, ec), dir.string(),
                     ": not a folder (expected one image per view)");
  std::vector<fs::path> names;
  for (const auto& entry : fs::recursive_directory_iterator(dir)) {
    if (entry.is_regular_file() && IsImageFile(entry.path())) {
      names.push_back(fs::relative(entry.path(), dir));
    }
  }
  std::sort(names.begin(), names.end());
  return names;
}

// The file in `dir` for `name`: the same relative path, or the same stem
// with another image extension; empty when there is none.
fs::path FindNamesake(const fs::path& dir, const fs::path& name) {
  std::error_code ec;
  if (fs::is_regular_file(dir / name, ec)) return dir / name;
  for (const char* ext : kImageExtensions) {
    fs::path candidate = dir / name;
    candidate.replace_extension(ext);
    if (fs::is_regular_file(candidate, ec)) return candidate;
  }
  return {};
}

struct Pair {
  std::string name;
  fs::path estimate, truth, extra;  // extra: mask or label image, optional
};

std::vector<Pair> MatchFiles(const fs::path& estimate_dir,
                             const fs::path& truth_dir,
                             const fs::path& extra_dir,
                             std::vector<std::string>* missing) {
  std::error_code ec;
  Require<FileError>(fs::is_directory(estimate_dir, ec), estimate_dir.string(),
                     ": not a folder");
  std::vector<Pair> pairs;
  for (const fs::path& name : ListImages(truth_dir)) {
    Pair pair{name.generic_string(),
              FindNamesake(estimate_dir, name),
              truth_dir / name,
              {}};
    if (pair.estimate.empty()) {
      missing->push_back(pair.name);
      continue;
    }
    if (!extra_dir.empty()) pair.extra = FindNamesake(extra_dir, name);
    pairs.push_back(pair);
  }
  Require<FileError>(!pairs.empty(), estimate_dir.string(), ": none of the ",
                     missing->size(), " images of ", truth_dir.string(),
                     " has a namesake here");
  return pairs;
}

// Runs score(i) for every i in parallel; rethrows the first failure.
template <typename Function>
void ParallelFor(size_t n, const Function& score) {
  std::exception_ptr failure;
#pragma omp parallel for schedule(dynamic, 1)
  for (int64_t i = 0; i < static_cast<int64_t>(n); ++i) {
    try {
      score(static_cast<size_t>(i));
    } catch (...) {
#pragma omp critical
      if (!failure) failure = std::current_exception();
    }
  }
  if (failure) std::rethrow_exception(failure);
}

// Prefixes an error with the file it came from, when it does not say.
[[noreturn]] void RethrowNaming(const std::string& file, const Error& e) {
  const std::string what = e.what();
  if (what.find(file) != std::string::npos) throw;
  throw FormatError(StrCat(file, ": ", what));
}

}  // namespace

ImageFolderMetrics EvaluateImageFolder(const fs::path& estimate_dir,
                                       const fs::path& truth_images,
                                       const fs::path& truth_masks,
                                       const ImageMetricsOptions& options) {
  std::string why;
  Require<OptionError>(options.Check(&why), "image metrics: ", why);
  ImageFolderMetrics metrics;
  metrics.masked = !truth_masks.empty();
  const std::vector<Pair> pairs =
      MatchFiles(estimate_dir, truth_images, truth_masks, &metrics.missing);
  metrics.images.resize(pairs.size());
  ParallelFor(pairs.size(), [&](size_t i) {
    const Pair& pair = pairs[i];
    try {
      cv::Mat mask;
      if (metrics.masked) {
        Require<FileError>(!pair.extra.empty(), truth_masks.string(),
                           ": no true mask for ", pair.name);
        mask = ReadImage(pair.extra, ImageReadMode::kGray);
      }
      metrics.images[i] = {pair.name,
                           CompareImages(ReadImage(pair.estimate),
                                         ReadImage(pair.truth), mask, options)};
    } catch (const Error& e) {
      RethrowNaming(pair.estimate.string(), e);
    }
  });
  std::vector<double> psnr, ssim;
  for (const NamedImageScores& image : metrics.images) {
    if (std::isfinite(image.scores.psnr_db))
      psnr.push_back(image.scores.psnr_db);
    ssim.push_back(image.scores.ssim);
  }
  metrics.psnr_db = Summarize(psnr);
  metrics.ssim = Summarize(ssim);
  return metrics;
}

MaskFolderMetrics EvaluateMaskFolder(const fs::path& estimate_dir,
                                     const fs::path& truth_masks,
                                     const fs::path& truth_labels,
                                     const MaskMetricsOptions& options) {
  std::string why;
  Require<OptionError>(options.Check(&why), "mask metrics: ", why);
  MaskFolderMetrics metrics;
  const std::vector<Pair> pairs =
      MatchFiles(estimate_dir, truth_masks, truth_labels, &metrics.missing);
  std::vector<MaskCounts> counts(pairs.size());
  ParallelFor(pairs.size(), [&](size_t i) {
    const Pair& pair = pairs[i];
    try {
      const cv::Mat labels =
          pair.extra.empty() ? cv::Mat()
                             : ReadImage(pair.extra, ImageReadMode::kUnchanged);
      counts[i] = CountMask(ReadImage(pair.estimate, ImageReadMode::kGray),
                            ReadImage(pair.truth, ImageReadMode::kGray), labels,
                            options);
    } catch (const Error& e) {
      RethrowNaming(pair.estimate.string(), e);
    }
  });
  MaskCounts total;
  std::vector<double> iou, boundary_f;
  for (size_t i = 0; i < pairs.size(); ++i) {
    total.Add(counts[i]);
    const MaskScores scores = ScoreMask(counts[i]);
    metrics.masks.push_back({pairs[i].name, scores});
    iou.push_back(scores.iou);
    boundary_f.push_back(scores.boundary_f);
  }
  metrics.pooled = ScoreMask(total);
  metrics.iou = Summarize(iou);
  metrics.boundary_f = Summarize(boundary_f);
  return metrics;
}

}  // namespace ento3d
