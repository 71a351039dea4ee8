// One view's focus stack -> one all-in-focus image registered to the
// reference slice: read the slices, align them (or take transforms
// estimated once for the rig), match their gain, fuse (focus_fusion.h).
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/option_set.h"
#include "stacking/focus_fusion.h"
#include "stacking/gain_field.h"
#include "stacking/slice_alignment.h"

namespace ento3d {

struct StackViewOptions {
  AlignOptions align;
  // false: the slices are used as they are (already registered).
  bool align_slices = true;
  GainModel gain = GainModel::kSmooth;
  FusionOptions fusion;
  // The slice the fused image is registered to (its pose is the rig's pose
  // at this rail position).
  int reference_slice = 0;
  // Keep the decoded 8-bit slices in memory between the passes (3 bytes
  // per pixel and slice: 270 MB for 18 slices at 5 MP); false decodes every
  // slice again for the second pass (slower, memory independent of N).
  bool cache_slices = true;
  // Warn when a slice's alignment correlation (ECC) is below this.
  double warn_correlation = 0.6;

  bool Check(std::string* error) const;
};

// Its fields, declared once (core/option_set.h): the flags of `ento3d
// stack`, its rig.yaml keys and its ranges.
void DescribeOptions(OptionSet<StackViewOptions>* set);

struct StackViewResult {
  FusionResult fusion;
  std::vector<SliceFromRef> transforms;  // per slice
  std::vector<GainField> gains;          // per slice
  std::vector<double> correlations;      // per slice (1 when not estimated)
  cv::Size size;
  int slices = 0;
  int reference_slice = 0;
  double read_seconds = 0;   // decoding (first pass)
  double align_seconds = 0;  // transforms and gains
  double fuse_seconds = 0;   // both fusion passes, including re-reads
  double total_seconds = 0;
  std::vector<std::string> warnings;
};

// Returns slice k as 8-bit BGR; throws for an unreadable slice. Called for
// slice 0 first, then for the others from several threads at once.
using SliceLoader = std::function<cv::Mat(int slice)>;

// Grey slices at `scale` of full resolution, for AlignStackSlices; `size`
// gets the full size. Throws FormatError when the slices differ in size.
std::vector<cv::Mat> LoadAlignmentSlices(int count, const SliceLoader& loader,
                                         double scale, cv::Size* size);

// Stacks `count` slices. `fixed_transforms`: null to align this view, or
// one transform per slice (estimated on other views). Throws OptionError
// for bad options, FormatError for slices of different sizes, and what the
// loader throws.
StackViewResult StackSlices(
    int count, const SliceLoader& loader, const StackViewOptions& options,
    const std::vector<SliceFromRef>* fixed_transforms = nullptr);

// The same for slice files (any format ReadImage decodes).
StackViewResult StackSliceFiles(
    const std::vector<std::filesystem::path>& files,
    const StackViewOptions& options,
    const std::vector<SliceFromRef>* fixed_transforms = nullptr);

}  // namespace ento3d
