#include "daisy_mvs/mvs_options.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/error.h"

namespace ento3d {

double DaisyMvsOptions::ShadingSigmaForWidth(int width) const {
  if (shading_removal_sigma > 0 || !camera_lamp || width <= 0)
    return shading_removal_sigma;
  return kCameraLampShadingSigma * width / kReferenceWidthPx;
}

DaisyOptions DaisyMvsOptions::DaisyForWidth(int width) const {
  DaisyOptions chosen = daisy;
  if (auto_daisy_radius && width > 0) {
    chosen.radius = std::max(
        kMinAutoDaisyRadius,
        static_cast<int>(std::lround(static_cast<double>(daisy.radius) *
                                     kAutoRadiusScale * width /
                                     kReferenceWidthPx)));
  }
  return chosen;
}

std::string DaisyMvsOptions::MatchingFingerprint() const {
  std::ostringstream out;
  out.precision(17);
  out << "daisy " << daisy.radius << " " << daisy.rings << " "
      << daisy.ring_samples << " " << daisy.orientations << " "
      << daisy.pre_smoothing_sigma << " " << daisy.kernel_truncation << " "
      << daisy.min_histogram_norm << " auto " << auto_daisy_radius
      << " shading " << shading_removal_sigma << " neighbours "
      << num_neighbours << " " << min_triangulation_angle_deg << " "
      << max_triangulation_angle_deg << " stride " << stride << " texture "
      << min_texture_std << " samples " << sample_step_px << " " << max_samples
      << " " << refinement_steps << " score " << score_sigma << " "
      << ratio_threshold << " " << second_best_exclusion << " consistency "
      << consistency_ground_px << " " << min_consistent_pairs << " dilation "
      << mask_dilation_px << " hmask " << mask_descriptor_histograms << " fill "
      << fill_background << " ncc " << ncc_window_radius << " "
      << ncc_silhouette_margin_px << " " << ncc_search_ground_px << " "
      << ncc_step_ground_px << " " << ncc_min_texture_std << " "
      << ncc_shading_removal_sigma << " carve " << search_carving_views << " "
      << search_carving_misses << " thin " << thin_part_max_half_width;
  return out.str();
}

bool DaisyMvsOptions::Check(std::string* error) const {
  auto fail = [&](const std::string& what) {
    *error = "DaisyMvsOptions::" + what;
    return false;
  };
  if (!daisy.Check(error)) return false;
  if (!(shading_removal_sigma >= 0))
    return fail(StrCat("shading_removal_sigma = ", shading_removal_sigma,
                       ". Violated constraint: shading_removal_sigma >= 0"));
  if (!(min_texture_std >= 0))
    return fail(StrCat("min_texture_std = ", min_texture_std,
                       ". Violated constraint: min_texture_std >= 0"));
  if (num_neighbours < 1)
    return fail(StrCat("num_neighbours = ", num_neighbours,
                       ". Violated constraint: num_neighbours >= 1"));
  if (!(min_triangulation_angle_deg >= 0 &&
        min_triangulation_angle_deg < max_triangulation_angle_deg &&
        max_triangulation_angle_deg <= 180)) {
    return fail("min/max_triangulation_angle_deg: need 0 <= min < max <= 180");
  }
  if (stride < 1)
    return fail(
        StrCat("stride = ", stride, ". Violated constraint: stride >= 1"));
  if (!(sample_step_px > 0))
    return fail(StrCat("sample_step_px = ", sample_step_px,
                       ". Violated constraint: sample_step_px > 0"));
  if (max_samples < 8)
    return fail(StrCat("max_samples = ", max_samples,
                       ". Violated constraint: max_samples >= 8"));
  if (ncc_silhouette_margin_px < 0 || ncc_silhouette_margin_px > 8)
    return fail(
        StrCat("ncc_silhouette_margin_px = ", ncc_silhouette_margin_px,
               ". Violated constraint: 0 <= ncc_silhouette_margin_px <= 8"));
  if (!(ncc_shading_removal_sigma >= 0))
    return fail(
        StrCat("ncc_shading_removal_sigma = ", ncc_shading_removal_sigma,
               ". Violated constraint: ncc_shading_removal_sigma >= 0"));
  if (!(ncc_min_texture_std >= 0))
    return fail(StrCat("ncc_min_texture_std = ", ncc_min_texture_std,
                       ". Violated constraint: ncc_min_texture_std >= 0"));
  if (!(thin_part_max_half_width >= 0 && thin_part_max_half_width <= 4))
    return fail(StrCat("thin_part_max_half_width = ", thin_part_max_half_width,
                       ". Violated constraint: 0 <= thin_part_max_half_width "
                       "<= 4"));
  if (ncc_window_radius < 0 || ncc_window_radius > 15)
    return fail(StrCat("ncc_window_radius = ", ncc_window_radius,
                       ". Violated constraint: 0 <= ncc_window_radius <= 15"));
  if (!(ncc_step_ground_px > 0 && ncc_search_ground_px >= ncc_step_ground_px))
    return fail(StrCat("ncc_search_ground_px = ", ncc_search_ground_px,
                       ", ncc_step_ground_px = ", ncc_step_ground_px,
                       ". Violated constraint: 0 < step <= search"));
  if (refinement_steps < 0 || refinement_steps > 64)
    return fail(StrCat("refinement_steps = ", refinement_steps,
                       ". Violated constraint: 0 <= refinement_steps <= 64"));
  if (search_carving_views < 0 || search_carving_misses < 0)
    return fail(StrCat("search_carving_views = ", search_carving_views,
                       ", search_carving_misses = ", search_carving_misses,
                       ". Violated constraint: both >= 0"));
  if (!(score_sigma > 0))
    return fail(StrCat("score_sigma = ", score_sigma,
                       ". Violated constraint: score_sigma > 0"));
  if (!(ratio_threshold >= 1))
    return fail(StrCat("ratio_threshold = ", ratio_threshold,
                       ". Violated constraint: ratio_threshold >= 1"));
  if (second_best_exclusion < 1)
    return fail("second_best_exclusion: must be >= 1");
  if (!(consistency_ground_px > 0))
    return fail("consistency_ground_px: must be > 0");
  if (min_consistent_pairs < 1 || min_consistent_pairs > num_neighbours) {
    return fail(StrCat(
        "min_consistent_pairs = ", min_consistent_pairs,
        ". Violated constraint: 1 <= min_consistent_pairs <= num_neighbours"));
  }
  if (cross_view_neighbours < 0)
    return fail(StrCat("cross_view_neighbours = ", cross_view_neighbours,
                       ". Violated constraint: cross_view_neighbours >= 0"));
  const int cross_views =
      cross_view_neighbours > 0 ? cross_view_neighbours : num_neighbours;
  if (cross_view_min_views < 0 || cross_view_min_views > cross_views) {
    return fail(StrCat("cross_view_min_views = ", cross_view_min_views,
                       ". Violated constraint: 0 <= cross_view_min_views <= ",
                       cross_views, " (the views compared)"));
  }
  if (!(cross_view_ground_px > 0))
    return fail("cross_view_ground_px: must be > 0");
  if (!(cross_view_max_angle_deg > min_triangulation_angle_deg &&
        cross_view_max_angle_deg <= 180)) {
    return fail(StrCat("cross_view_max_angle_deg = ", cross_view_max_angle_deg,
                       ". Violated constraint: min_triangulation_angle_deg < "
                       "cross_view_max_angle_deg <= 180"));
  }
  if (mask_dilation_px < 0 || allowed_mask_misses < 0)
    return fail("mask_dilation_px/allowed_mask_misses: must be >= 0");
  if (!(descriptor_cache_gb > 0))
    return fail("descriptor_cache_gb: must be > 0");
  return true;
}

}  // namespace ento3d
