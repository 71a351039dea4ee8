// Alignment of a view's focus slices to its reference slice. The camera
// moves along its axis between slices, so each slice is magnified (and the
// lens breathes) relative to the next: a similarity or affine transform per
// slice, estimated by coarse-to-fine ECC (Evangelidis and Psarakis 2008)
// between neighbouring slices, whose blur differs least, and chained to the
// reference.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/option_set.h"

namespace ento3d {

enum class AlignModel {
  kSimilarity,  // scale, rotation, translation (the rail's magnification)
  kAffine,      // also shear and anisotropic scale (a tilted rail)
};

// How a view's transforms follow from its neighbouring pairs.
enum class AlignChain {
  // The rig's rail: the slice in focus is always the same distance from
  // the camera, so the in-focus content of slice k is magnified (and
  // shifted) linearly in k - reference. One increment, the median over the
  // pairs, gives every slice. Composing pairs instead would compound the
  // magnification of different depths.
  kLinearRail,
  // Each slice through its neighbours' transforms. Measured on synth
  // stacks this is the better of the two (ECC pairs do not isolate the
  // in-focus plane well enough for one shared increment), so the default.
  kChained,
};

// What the rig says about one view's slices (acquisition.json, rig.yaml):
// the camera travels along its axis by rail_mm[k] and always focuses
// focus_distance_mm in front of itself, so the content sharp in slice k lies
// at depth focus + rail[k] - rail[ref] from the reference camera and is
// magnified by (focus + rail[k] - rail[ref]) / focus about the principal
// point. That is the starting point ECC needs: at 1 mm steps over 25 slices
// the magnification changes by ~27 %, far beyond ECC's capture range.
struct RailGeometry {
  // Camera travel per slice in mm (empty: unknown, start from identity).
  std::vector<double> rail_mm;
  // Camera centre to the plane in focus, mm (0: unknown).
  double focus_distance_mm = 0;
  // Principal point's offset from the image centre, full-resolution pixels
  // (rig.yaml's camera.principal_point_offset_px).
  cv::Point2d principal_point_offset_px{0, 0};

  // Usable for a view of `slices` slices.
  bool Valid(int slices) const;
};

struct AlignOptions {
  // Per view: the rail positions (see RailGeometry); unknown by default.
  RailGeometry rail;
  // With a valid rail: refine its transforms by chained ECC between
  // neighbouring slices (a refined slice further than max_rail_deviation
  // from the prediction keeps it). Off by default: the chain drifts; for a
  // lens that breathes, try it (docs/tuning.md: AlignOptions::refine_rail).
  bool refine_rail = false;
  // Largest accepted refinement: relative scale change, and shift in pixels
  // at the finest ECC level.
  double max_rail_deviation = 0.02;
  AlignModel model = AlignModel::kSimilarity;
  AlignChain chain = AlignChain::kChained;
  // Pair alignment weighs only pixels that are sharp in either slice (focus
  // above this multiple of the noise floor): blurred content sits at other
  // depths and has another magnification. 0 uses every pixel.
  double focus_mask_ratio = 6.0;
  // Finest ECC level as a fraction of full resolution (1 = full; 0.5 halves
  // the cost per iteration at ~0.1 px of accuracy).
  double finest_scale = 0.5;
  // ...and at most this many pixels wide (ECC's cost grows with the area;
  // sub-pixel accuracy at this width is ~0.1 px at 5 MP).
  int finest_max_width = 720;
  // Coarsest level: its short side in pixels (large motion is found there).
  int coarsest_size = 80;
  // ECC stopping criteria per level.
  int max_iterations = 30;
  double epsilon = 1e-4;
  // Gaussian smoothing inside ECC (odd, pixels).
  int gauss_filter_size = 5;

  bool Check(std::string* error) const;
};

// Its fields, declared once (core/option_set.h): the flags of `ento3d
// stack`, its rig.yaml keys and its ranges.
void DescribeOptions(OptionSet<AlignOptions>* set);

// 2x3 matrix mapping reference-frame pixel coordinates to slice pixel
// coordinates (what cv::warpAffine with WARP_INVERSE_MAP takes).
using SliceFromRef = cv::Matx23d;

struct PairAlignment {
  cv::Matx23d input_from_template = cv::Matx23d(1, 0, 0, 0, 1, 0);
  double correlation = 0;  // ECC at the finest level (1: perfect)
  bool converged = false;  // every level converged
};

// Aligns `input` to `template_image` (both 8-bit or float grey, same size),
// starting from `initial`.
// `input_mask`: optional CV_8U in the input's frame (pixels to use).
PairAlignment AlignPair(const cv::Mat& template_image, const cv::Mat& input,
                        const cv::Matx23d& initial, const AlignOptions& options,
                        const cv::Mat& input_mask = cv::Mat());

// One view: grey slices (any resolution; `scale` = their size / full size),
// each aligned to its neighbour toward `reference` and chained. Returns one
// SliceFromRef per slice in full-resolution pixels (identity at reference);
// `correlations` (optional) gets each pair's ECC.
std::vector<SliceFromRef> AlignStackSlices(
    const std::vector<cv::Mat>& gray_slices, int reference, double scale,
    const AlignOptions& options, std::vector<double>* correlations = nullptr);

// The similarities `rail` implies for the content in focus in each slice
// (full-resolution pixels of images of `size`; identity at `reference`).
std::vector<SliceFromRef> RailTransforms(const RailGeometry& rail,
                                         int reference, cv::Size size);

// Element-wise median of the transforms of several views (one vector per
// view, same slice count): the per-slice-index transforms reused for every
// view of a rig with fixed rail steps.
std::vector<SliceFromRef> MedianTransforms(
    const std::vector<std::vector<SliceFromRef>>& per_view);

// The scale of the finest ECC level for images `width` pixels wide.
double AlignmentScale(int width, const AlignOptions& options);

// The scale of a transform (sqrt of |det|): > 1 when the slice is magnified.
double TransformScale(const cv::Matx23d& transform);

cv::Matx23d ComposeAffine(const cv::Matx23d& outer, const cv::Matx23d& inner);
cv::Matx23d InvertAffine(const cv::Matx23d& transform);

// Pixels of the reference frame that map inside the slice (more than
// `margin` pixels from its border): CV_8U 255 / 0.
cv::Mat ValidRegion(const SliceFromRef& slice_from_ref, cv::Size size,
                    double margin = 1.0);
// The same into `valid`, reusing its buffer.
void ValidRegionInto(const SliceFromRef& slice_from_ref, cv::Size size,
                     double margin, cv::Mat* valid);

}  // namespace ento3d
