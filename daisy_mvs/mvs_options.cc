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

void DescribeOptions(OptionSet<DaisyMvsOptions>* set) {
  using O = DaisyMvsOptions;
  set->Include("daisy", &O::daisy);
  set->Add("auto-daisy-radius", &O::auto_daisy_radius,
           "Scale the DAISY radius with the image width (false: daisy-radius "
           "in pixels as given)");
  set->Add("shading-sigma", &O::shading_removal_sigma,
           "Divide images by their blur of this sigma, in pixels, before the "
           "descriptors (0 = off, or the camera lamp's with camera-lamp)")
      .AtLeast(0);
  set->Add("camera-lamp", &O::camera_lamp,
           "The lamp moves with the camera: with shading-sigma 0, remove "
           "shading with a sigma of 6.84 px per 2736 px of image width");
  set->Add("fill-background", &O::fill_background,
           "Fill the background outside the masks from the nearest specimen "
           "pixel before the descriptors");
  set->Add("neighbours", &O::num_neighbours,
           "Neighbour views matched against each reference view")
      .AtLeast(1);
  set->Add("min-triangulation-angle-deg", &O::min_triangulation_angle_deg,
           "Smallest angle between a neighbour and the reference view at "
           "the scene centre, in degrees")
      .AtLeast(0);
  set->Add("max-triangulation-angle-deg", &O::max_triangulation_angle_deg,
           "Largest angle between a neighbour and the reference view at the "
           "scene centre, in degrees")
      .AtMost(180);
  set->Add("stride", &O::stride, "Match every N-th pixel in x and y")
      .AtLeast(1);
  set->Add("min-texture", &O::min_texture_std,
           "Leave unmatched the pixels whose grey levels vary by less than "
           "this standard deviation over the descriptor's window (0 = match "
           "all)")
      .AtLeast(0);
  set->Add("sample-step-px", &O::sample_step_px,
           "Spacing of the depth samples along the epipolar line, in pixels "
           "of the neighbour view")
      .Above(0);
  set->Add("max-samples", &O::max_samples,
           "Most depth samples on one epipolar segment")
      .AtLeast(8);
  set->Add("refine-steps", &O::refinement_steps,
           "Sub-sample refinement steps per sample (0 = parabola only)")
      .Range(0, 64);
  set->Add("ncc-radius", &O::ncc_window_radius,
           "Photometric refinement window radius in pixels (0 = off)")
      .Range(0, 15);
  set->Add("ncc-margin-px", &O::ncc_silhouette_margin_px,
           "Pixels at the mask's edge left out of refinement windows")
      .Range(0, 8);
  set->Add("ncc-search-px", &O::ncc_search_ground_px,
           "Photometric refinement search range, +- ground pixels (at least "
           "ncc-step-ground-px)")
      .Above(0);
  set->Add("ncc-step-ground-px", &O::ncc_step_ground_px,
           "Photometric refinement search step, in ground pixels")
      .Above(0);
  set->Add("ncc-min-texture", &O::ncc_min_texture_std,
           "Keep DAISY's depth where the NCC window's grey levels vary by "
           "less than this standard deviation (too flat to refine)")
      .AtLeast(0);
  set->Add("ncc-shading-sigma", &O::ncc_shading_removal_sigma,
           "Divide images by their blur of this sigma, in pixels, before the "
           "NCC refinement (0 = off)")
      .AtLeast(0);
  set->Add("thin-parts", &O::thin_part_max_half_width,
           "Move unrefined depths on parts at most this many DAISY radii wide "
           "either side of their centre line from the part's axis to its "
           "round surface (0 = off)")
      .Range(0, 4);
  set->Add("mask-descriptor-histograms", &O::mask_descriptor_histograms,
           "Compare only the descriptor histograms whose grid point lies "
           "inside the reference view's mask");
  set->Add("carve-views", &O::search_carving_views,
           "Views about 90 degrees away whose masks bound the depth search "
           "(the visual hull; 0 = the whole sphere)")
      .AtLeast(0);
  set->Add("carve-misses", &O::search_carving_misses,
           "Of those, masks a searched point may fall outside")
      .AtLeast(0);
  set->Add("score-sigma", &O::score_sigma,
           "Sigma of the match score exp(-distance^2 / sigma) between unit "
           "descriptors")
      .Above(0);
  set->Add("ratio", &O::ratio_threshold,
           "Best/second-best score ratio to accept a depth")
      .AtLeast(1);
  set->Add("second-best-exclusion", &O::second_best_exclusion,
           "Samples either side of the best left out of the second-best "
           "search")
      .AtLeast(1);
  set->Add("consistency-px", &O::consistency_ground_px,
           "Depth agreement tolerance between neighbour pairs, in ground "
           "pixels")
      .Above(0);
  set->Add("min-consistent", &O::min_consistent_pairs,
           "Neighbour pairs (itself included) that must agree on a depth (at "
           "most neighbours)")
      .AtLeast(1);
  set->Add("cross-view", &O::cross_view_min_views,
           "Depth maps of other views that must confirm a depth (0 = keep "
           "every depth)")
      .AtLeast(0);
  set->Add("cross-view-px", &O::cross_view_ground_px,
           "Cross-view agreement tolerance, in ground pixels")
      .Above(0);
  set->Add("cross-view-average", &O::cross_view_average,
           "Replace each depth by the median of it and the agreeing depths of "
           "other views");
  set->Add("cross-view-views", &O::cross_view_neighbours,
           "Views whose depth maps confirm and average each view's (0 = the "
           "views it was matched with)")
      .AtLeast(0);
  set->Add("cross-view-angle", &O::cross_view_max_angle_deg,
           "Largest angle (degrees, at the scene centre) between a view and "
           "those whose depth maps confirm and average it")
      .AtMost(180);
  set->Add("mask-dilation-px", &O::mask_dilation_px,
           "Pixels the masks are dilated by before matching and filtering")
      .AtLeast(0);
  set->Add("mask-misses", &O::allowed_mask_misses,
           "Views whose mask a point may fall outside (0 = strict carving)")
      .AtLeast(0);
  set->Add("sphere-radius", &O::bounding_sphere_radius,
           "Scene radius around the origin, in world units (mm); 0 = from "
           "sparse points or cameras");
  set->Add("cache-gb", &O::descriptor_cache_gb,
           "Memory for cached descriptors, in GB")
      .Above(0);
}

bool DaisyMvsOptions::Check(std::string* error) const {
  // The declared ranges, the DAISY descriptor's included.
  if (!CheckDeclaredRanges(*this, error)) return false;
  if (!(min_triangulation_angle_deg < max_triangulation_angle_deg)) {
    *error =
        StrCat("min-triangulation-angle-deg = ", min_triangulation_angle_deg,
               ", max-triangulation-angle-deg = ", max_triangulation_angle_deg,
               ": need min-triangulation-angle-deg < "
               "max-triangulation-angle-deg");
    return false;
  }
  if (!(ncc_search_ground_px >= ncc_step_ground_px)) {
    *error = StrCat("ncc-search-px = ", ncc_search_ground_px,
                    ", ncc-step-ground-px = ", ncc_step_ground_px,
                    ": need ncc-step-ground-px <= ncc-search-px");
    return false;
  }
  if (min_consistent_pairs > num_neighbours) {
    *error = StrCat("min-consistent = ", min_consistent_pairs,
                    ", neighbours = ", num_neighbours,
                    ": need min-consistent <= neighbours");
    return false;
  }
  const int cross_views =
      cross_view_neighbours > 0 ? cross_view_neighbours : num_neighbours;
  if (cross_view_min_views > cross_views) {
    *error = StrCat("cross-view = ", cross_view_min_views,
                    ": need at most the views compared, ", cross_views,
                    " (cross-view-views, or neighbours when that is 0)");
    return false;
  }
  if (!(cross_view_max_angle_deg > min_triangulation_angle_deg)) {
    *error =
        StrCat("cross-view-angle = ", cross_view_max_angle_deg,
               ", min-triangulation-angle-deg = ", min_triangulation_angle_deg,
               ": need cross-view-angle > min-triangulation-angle-deg");
    return false;
  }
  return true;
}

}  // namespace ento3d
