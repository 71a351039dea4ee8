// Specimen vs background for one view. The evidence of each pixel is its
// colour distance to the background model (background_model.h) in units of
// the noise; a pixel that is only darker than the background, with the
// background's chromaticity and no sharp texture, is a shadow and counts by
// its chromatic distance alone. Pixels with strong evidence seed the mask,
// which grows by hysteresis through weaker evidence (and through sharp
// texture, from the focus measure) — connectivity to a seed, not size, so a
// 1-pixel antenna attached to the body survives while noise does not; holes
// whose colour is tinted (translucent wing cells) are filled, clear
// background holes between legs are not. Pixels that some focus slice showed
// as plain background (the stacking's cleanest-slice map) are defocus haze,
// not specimen; so are dim pixels beside parts at different depths (the
// stacking's slice map), which no slice shows clean. A guided filter then
// snaps the outline to the image's edges without removing seeded pixels.
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/option_set.h"

#include "stacking/background_model.h"

namespace ento3d {

struct MaskOptions {
  BackgroundModelOptions background;
  // Evidence (RMS colour distance over channels / noise sigma) that seeds
  // the specimen, and that extends it from a seed.
  double seed_distance = 8.0;
  double grow_distance = 4.0;
  // Least noise sigma assumed, in grey levels: a fused stack's background
  // is averaged nearly noise-free, and faint defocus haloes must not count.
  double min_noise_sigma = 2.0;
  // A pixel darker than the background by at most this factor (0.4: 60 %
  // darker), with its chromaticity, is a shadow candidate.
  double shadow_min_brightness = 0.35;
  // Focus ratio (focus measure / noise floor) from which a pixel is sharp
  // texture: never a shadow, and grows the mask.
  double texture_focus_ratio = 8.0;
  // Background between two nearby parts, darkened by their blur: a pixel
  // with less than valley_ratio of the evidence found on both sides of it
  // (within valley_radius pixels, along a row, column or diagonal) is not
  // specimen. 0 radius: off.
  int valley_radius = 2;
  double valley_ratio = 0.5;
  // Defocus haze: next to a part, every slice but the one in focus spreads
  // the part's blur over the background, and where two parts at different
  // depths are close the fused image keeps some of it. A pixel that some
  // slice shows within this RMS distance of the background (grey levels;
  // the stacking's cleanest_distance) is background. 0: off.
  double clean_background_distance = 8.0;
  // An outline pixel stays when its evidence is at least outline_keep_ratio
  // of the strongest within outline_trim_radius (pixels; 1: neighbours
  // only): when the specimen covers most of it. A little over half: a fused
  // stack's outline is a little softer than a single sharp image's.
  int outline_trim_radius = 1;
  double outline_keep_ratio = 0.55;
  // Trimming repeats, peeling one layer of mixed pixels each time, until
  // none is left or this many passes (0: no trimming): the blur of parts
  // at other depths can leave several layers beside a leg. A pixel at
  // least outline_keep_ratio as strong as every mask pixel around it is
  // never peeled, so thin legs stay.
  int outline_trim_passes = 8;
  // Defocus haze between parts at different depths (two legs crossing in
  // view, a leg below the body): no slice is free of both parts' blur, so
  // the cleanest-slice test keeps it. With the stacking's slice map, a mask
  // pixel whose evidence is under haze_keep_ratio of the strongest within
  // haze_reach_px, where the pixels that outshine it lie at depths
  // haze_min_depth_span or more slices apart, is haze; such pixels are
  // peeled from the outline and from filled holes inwards. Parts within
  // that span of each other cannot haze the gap between them (the slice in
  // focus shows it clean), so a tinted hole with membrane_depth_share of
  // the mask around it at one depth is a membrane that stays, whatever the
  // cleanest slice shows. 0 reach: off; without a slice map (a single
  // photograph) both are off (docs/tuning.md: MaskOptions::haze_reach_px).
  int haze_reach_px = 8;
  double haze_keep_ratio = 0.45;
  double haze_min_depth_span = 4.0;
  double membrane_depth_share = 0.7;
  // Holes in the mask are filled when their mean evidence reaches this (a
  // tinted translucent membrane) or they are smaller than max_hole_px.
  double hole_fill_distance = 1.6;
  int max_hole_px = 16;
  // The tint of a hole is its mean evidence over pixels further than this
  // from the mask (the outline's blur darkens the rest); holes thinner than
  // twice this fill only by size.
  double hole_inset_px = 1.5;
  // Guided-filter refinement of the outline (radius in pixels, 0 off).
  int guided_radius = 2;
  double guided_epsilon = 0.01;
  // Fewer specimen pixels than this fraction of the frame: the view shows
  // no specimen (an error for that view).
  double min_specimen_fraction = 1e-4;
  // Parts of the mask (8-connected) smaller than this many pixels and more
  // than 4 pixels from every larger part are dropped: dust and debris on
  // the backdrop are specimen-coloured seeds of their own, while a faint
  // antenna broken into dashes stays. Off by default: a pinned specimen's
  // silhouette can show a leg tip apart from the body, and it must stay.
  int min_part_px = 0;

  bool Check(std::string* error) const;
};

// Its fields, declared once (core/option_set.h): the flags of `ento3d
// mask`, its rig.yaml keys and its ranges.
void DescribeOptions(OptionSet<MaskOptions>* set);

struct MaskResult {
  cv::Mat mask;      // CV_8U 255 specimen, 0 background
  cv::Mat evidence;  // CV_32F colour distance / noise (shadows: chromatic)
  // Pixels with some evidence that a slice showed as plain background.
  int haze_pixels = 0;
  // Pixels peeled as haze between parts at different depths.
  int depth_haze_pixels = 0;
  cv::Vec3d noise_sigma;
  double specimen_fraction = 0;
  int holes_filled = 0;
  int shadow_pixels = 0;  // candidates that were not taken as specimen
  int parts_dropped = 0;  // parts under min_part_px
};

// `image`: CV_8UC3 (an all-in-focus view). `focus_ratio`: the stacking's
// CV_32F best focus / noise floor, or empty to measure it on the image.
// `cleanest_distance`: the stacking's (FusionResult), or empty.
// `slice_map`: the stacking's CV_32F slice index per pixel (coarse depth;
// FusionResult::slice_map or focus/NAME_index.png), or empty.
// `empty_shot`: optional photograph of the empty background. Throws
// OptionError for bad options, Error for mismatched inputs or a view in
// which no specimen is found.
MaskResult ComputeSpecimenMask(const cv::Mat& image, const cv::Mat& focus_ratio,
                               const cv::Mat& empty_shot,
                               const MaskOptions& options,
                               const cv::Mat& cleanest_distance = cv::Mat(),
                               const cv::Mat& slice_map = cv::Mat());

}  // namespace ento3d
