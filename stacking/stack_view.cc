#include "stacking/stack_view.h"

#include <chrono>
#include <exception>

#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "core/image_io.h"

namespace ento3d {
namespace {

using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

bool IsIdentity(const cv::Matx23d& m) {
  return cv::norm(m - cv::Matx23d(1, 0, 0, 0, 1, 0), cv::NORM_INF) < 1e-9;
}

// The transform between the same frames at `scale` of full resolution.
cv::Matx23d AtScale(const cv::Matx23d& full, double scale) {
  const double offset = 0.5 * scale - 0.5;
  const cv::Matx23d to_small(scale, 0, offset, 0, scale, offset);
  return ComposeAffine(to_small, ComposeAffine(full, InvertAffine(to_small)));
}

// Size of the small colour images the gain is fitted on.
constexpr double kGainImageWidth = 320;

cv::Mat SmallColour(const cv::Mat& image, double scale) {
  cv::Mat small, f;
  cv::resize(image, small, cv::Size(), scale, scale, cv::INTER_AREA);
  small.convertTo(f, CV_32FC3);
  return f;
}

void CheckSliceSize(const cv::Mat& image, cv::Size size, int k) {
  Require<FormatError>(image.size() == size, "slice ", k, " is ", image.cols,
                       "x", image.rows, " but slice 0 is ", size.width, "x",
                       size.height,
                       ": every slice of a stack must have one size (was "
                       "the camera's resolution changed mid-stack?)");
}

}  // namespace

void DescribeOptions(OptionSet<StackViewOptions>* set) {
  using O = StackViewOptions;
  set->Include("", &O::align);
  set->Add("align-slices", &O::align_slices,
           "Align the slices (false: they are registered already)");
  set->AddChoice("gain", &O::gain, {"none", "global", "smooth"},
                 "Photometric matching of the slices: none, global or smooth "
                 "(a quadratic field: vignetting, flicker)");
  set->Include("", &O::fusion);
  set->Add("cache-slices", &O::cache_slices,
           "Keep the decoded slices in memory between the two passes "
           "(false: decode them again; memory independent of the slice "
           "count)");
  set->Add("warn-correlation", &O::warn_correlation,
           "Warn when a slice's alignment correlation (ECC) is below this")
      .Range(0, 1);
}

bool StackViewOptions::Check(std::string* error) const {
  // The declared ranges, those of the alignment and the fusion included;
  // then their checks of several fields.
  if (!CheckDeclaredRanges(*this, error)) return false;
  if (!align.Check(error) || !fusion.Check(error)) return false;
  // Not declared: the stack step sets it per view (StackFolderOptions).
  if (reference_slice < 0) {
    *error = StrCat("reference_slice = ", reference_slice, ": must be >= 0");
    return false;
  }
  return true;
}

std::vector<cv::Mat> LoadAlignmentSlices(int count, const SliceLoader& loader,
                                         double scale, cv::Size* size) {
  std::vector<cv::Mat> grays(count);
  cv::Mat gray;
  for (int k = 0; k < count; ++k) {
    const cv::Mat image = loader(k);
    if (k == 0) *size = image.size();
    CheckSliceSize(image, *size, k);
    cv::cvtColor(image, gray, cv::COLOR_BGR2GRAY);
    cv::resize(gray, grays[k], cv::Size(), scale, scale, cv::INTER_AREA);
  }
  return grays;
}

StackViewResult StackSlices(int count, const SliceLoader& loader,
                            const StackViewOptions& options,
                            const std::vector<SliceFromRef>* fixed_transforms) {
  std::string error;
  Require<OptionError>(options.Check(&error), "stack: ", error);
  Require<FormatError>(count >= 1, "stack: a view without slices");
  Require<OptionError>(options.reference_slice < count,
                       "stack: reference slice ", options.reference_slice,
                       " but the view has ", count, " slices (0..", count - 1,
                       "); set reference_slice");
  Require<OptionError>(
      !fixed_transforms || static_cast<int>(fixed_transforms->size()) == count,
      "stack: ", fixed_transforms ? fixed_transforms->size() : 0,
      " reused transforms for a view of ", count, " slices");
  const Clock::time_point start = Clock::now();
  StackViewResult result;
  result.slices = count;
  result.reference_slice = options.reference_slice;

  // First pass over the files: sizes, small copies for alignment and gain.
  // The loader is called from several threads at once after slice 0.
  Clock::time_point t = Clock::now();
  std::vector<cv::Mat> cache(options.cache_slices ? count : 0);
  std::vector<cv::Mat> grays(count), colours(count);
  const bool estimate = options.align_slices && !fixed_transforms;
  double gain_scale = 1, align_scale = 1;
  auto keep_slice = [&](int k, cv::Mat image) {
    CheckSliceSize(image, result.size, k);
    if (estimate) {
      cv::Mat gray;
      cv::cvtColor(image, gray, cv::COLOR_BGR2GRAY);
      cv::resize(gray, grays[k], cv::Size(), align_scale, align_scale,
                 cv::INTER_AREA);
    }
    if (options.gain != GainModel::kNone) {
      colours[k] = SmallColour(image, gain_scale);
    }
    if (options.cache_slices) cache[k] = std::move(image);
  };
  {
    // Slice 0 gives the frame's size; the others are decoded in parallel
    // (decoding one PNG is single-threaded and most of the reading time).
    cv::Mat first = loader(0);
    result.size = first.size();
    gain_scale = std::min(1.0, kGainImageWidth / first.cols);
    align_scale = AlignmentScale(first.cols, options.align);
    keep_slice(0, std::move(first));
  }
  // The first failing slice's error, as a sequential read would report.
  std::exception_ptr failure;
  int failed_slice = count;
#pragma omp parallel for schedule(dynamic, 1)
  for (int k = 1; k < count; ++k) {
    try {
      keep_slice(k, loader(k));
    } catch (...) {
#pragma omp critical(stack_read_failure)
      if (k < failed_slice) {
        failed_slice = k;
        failure = std::current_exception();
      }
    }
  }
  if (failure) std::rethrow_exception(failure);
  result.read_seconds = SecondsSince(t);

  t = Clock::now();
  if (fixed_transforms) {
    result.transforms = *fixed_transforms;
    result.correlations.assign(count, 1.0);
  } else if (estimate) {
    result.transforms =
        AlignStackSlices(grays, options.reference_slice, align_scale,
                         options.align, &result.correlations);
  } else {
    result.transforms.assign(count, cv::Matx23d(1, 0, 0, 0, 1, 0));
    result.correlations.assign(count, 1.0);
  }
  for (int k = 0; k < count; ++k) {
    if (result.correlations[k] < options.warn_correlation) {
      result.warnings.push_back(
          StrCat("slice ", k, " aligned poorly (ECC correlation ",
                 result.correlations[k], "); check it is of this view"));
    }
  }
  result.gains.assign(count, GainField());
  if (options.gain != GainModel::kNone) {
    const cv::Mat& reference = colours[options.reference_slice];
    for (int k = 0; k < count; ++k) {
      if (k == options.reference_slice) continue;
      const cv::Matx23d small = AtScale(result.transforms[k], gain_scale);
      cv::Mat warped;
      cv::warpAffine(colours[k], warped, small, reference.size(),
                     cv::INTER_LINEAR | cv::WARP_INVERSE_MAP,
                     cv::BORDER_REPLICATE);
      const cv::Mat valid = ValidRegion(small, reference.size(), 2.0);
      result.gains[k] = EstimateGainField(reference, warped, valid, result.size,
                                          options.gain);
    }
  }
  result.align_seconds = SecondsSince(t);

  // Fusion; the second pass reuses the warped slices when they are cached.
  t = Clock::now();
  std::vector<bool> warped(count, false);
  cv::Mat aligned, uncached;
  SliceSource source;
  source.count = count;
  source.size = result.size;
  source.reference = options.reference_slice;
  source.get = [&](int k, cv::Mat* image, cv::Mat* valid) {
    if (!options.cache_slices) uncached = loader(k);
    cv::Mat& slice = options.cache_slices ? cache[k] : uncached;
    CheckSliceSize(slice, result.size, k);
    const cv::Matx23d& m = result.transforms[k];
    const bool identity = IsIdentity(m);
    if (!identity && !warped[k]) {
      // Warp into a reused buffer and swap: no fresh allocation per slice.
      cv::warpAffine(slice, aligned, m, result.size,
                     cv::INTER_CUBIC | cv::WARP_INVERSE_MAP,
                     cv::BORDER_REPLICATE);
      std::swap(slice, aligned);
      if (options.cache_slices) warped[k] = true;
    }
    slice.convertTo(*image, CV_32FC3);
    if (options.gain != GainModel::kNone) result.gains[k].Apply(image);
    if (identity) {
      valid->release();
    } else {
      ValidRegionInto(m, result.size, 1.0, valid);
    }
  };
  result.fusion = FuseStack(source, options.fusion);
  result.fuse_seconds = SecondsSince(t);
  result.total_seconds = SecondsSince(start);
  return result;
}

StackViewResult StackSliceFiles(
    const std::vector<std::filesystem::path>& files,
    const StackViewOptions& options,
    const std::vector<SliceFromRef>* fixed_transforms) {
  const SliceLoader loader = [&files](int k) {
    return ReadImage(files[k], ImageReadMode::kColor);
  };
  return StackSlices(static_cast<int>(files.size()), loader, options,
                     fixed_transforms);
}

}  // namespace ento3d
