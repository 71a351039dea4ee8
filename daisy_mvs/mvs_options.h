// Options of DAISY multi-view stereo (docs/methods.md §1, after Tola, Strecha
// and Fua 2012). Where the paper gives a constant it is the default; why the
// others have their values, with the measurements: docs/tuning.md.
#pragma once

#include <string>

#include "core/option_set.h"
#include "daisy_mvs/daisy_options.h"

namespace ento3d {

struct DaisyMvsOptions {
  DaisyOptions daisy;
  // Scale DAISY's radius with the image. When on, daisy.radius (Tola's
  // 15 px) becomes 15 * kAutoRadiusScale * width / 2736, never below
  // kMinAutoDaisyRadius; off keeps it. A window wider than a leg matches
  // behind the surface (docs/tuning.md: DaisyMvsOptions::auto_daisy_radius).
  bool auto_daisy_radius = true;
  static constexpr double kAutoRadiusScale = 0.55;
  static constexpr int kMinAutoDaisyRadius = 4;
  static constexpr int kReferenceWidthPx = 2736;
  // daisy with the radius chosen for views `width` pixels wide.
  DaisyOptions DaisyForWidth(int width) const;

  // Before the descriptors, each image may be divided by its Gaussian blur
  // of shading_removal_sigma pixels, removing smooth shading that follows a
  // lamp mounted on the camera. 0 (the default) is off, unless
  // `camera_lamp` (the rig: `ento3d densify` sets it in a folder with a
  // rig.yaml) makes it kCameraLampShadingSigma at the rig's 2736 px width,
  // scaled to the image width like the DAISY radius (texture and shading
  // both scale with it). Off otherwise: under fixed lights the shading is
  // the same in every view, a signal to match (docs/tuning.md:
  // DaisyMvsOptions::shading_removal_sigma).
  double shading_removal_sigma = 0.0;
  bool camera_lamp = false;
  static constexpr double kCameraLampShadingSigma = 6.84;  // 4 at 1600 px
  // shading_removal_sigma, or the camera lamp's for views `width` wide.
  double ShadingSigmaForWidth(int width) const;

  // Before the descriptors, background pixels (outside the view's mask)
  // take the value of their nearest specimen pixel, so that silhouettes,
  // which move with a thin part's axis rather than its surface, leave no
  // gradient to match.
  bool fill_background = true;

  // Neighbour views matched against each reference view.
  int num_neighbours = 4;
  // Neighbours must see the scene centre at a triangulation angle in this
  // range (degrees) from the reference view.
  double min_triangulation_angle_deg = 5.0;
  double max_triangulation_angle_deg = 50.0;

  // Reference pixels are matched every `stride` pixels in x and y.
  int stride = 1;
  // Reference pixels whose grey levels vary by less than this standard
  // deviation over the descriptor's support (a (2R+1)^2 window of the
  // image as given, before background filling) are not matched (0 = all
  // are). There is nothing to match in them but noise, which DAISY's
  // normalisation makes look like texture; 1 keeps smooth wing membrane
  // (docs/tuning.md: DaisyMvsOptions::min_texture_std).
  double min_texture_std = 1.0;
  // Depth samples along the epipolar line are this many pixels apart in the
  // neighbour view (about one pixel, as the paper).
  double sample_step_px = 1.0;
  // Most samples on one epipolar segment (bounds the work per pixel).
  int max_samples = 1500;

  // Sub-sample refinement: after a parabola through the best sample and its
  // neighbours, the distance to bilinearly interpolated neighbour
  // descriptors is searched at 1/N-sample steps over +-1 sample (0 = only
  // the parabola).
  int refinement_steps = 8;

  // Photometric refinement after the consistency test
  // (photometric_refinement.h): each depth moves along its ray, within
  // ncc_search_ground_px ground pixels, to the best mean normalised
  // cross-correlation of a (2 r + 1)^2 window with the neighbours, searched
  // at ncc_step_ground_px steps (r = ncc_window_radius; 0 = off).
  // Window pixels within ncc_silhouette_margin_px of a mask's edge are left
  // out (mixed with the background, and moving with the part's axis).
  // Windows whose grey levels vary by less than ncc_min_texture_std
  // (standard deviation over the window's specimen pixels) are too flat for
  // their correlation to mean anything: kept as matched (docs/tuning.md:
  // DaisyMvsOptions::ncc_min_texture_std).
  int ncc_window_radius = 2;
  int ncc_silhouette_margin_px = 2;
  double ncc_search_ground_px = 6.0;
  double ncc_step_ground_px = 0.25;
  double ncc_min_texture_std = 1.0;
  // The refinement correlates images divided by their Gaussian blur of
  // this sigma (pixels; 0 = the grey images as they are), background filled
  // first: a lamp that moves with the camera shades the same surface point
  // differently in each view, and NCC, which ignores only a window's gain
  // and offset, follows the shading behind a curved surface. Then
  // ncc_min_texture_std is in units of that ratio image (96 grey levels per
  // unit ratio: 1 is a 1 % contrast) (docs/tuning.md:
  // DaisyMvsOptions::ncc_shading_removal_sigma).
  double ncc_shading_removal_sigma = 3.0;

  // Depths on parts at most this many DAISY radii wide on either side of
  // their centre line in the mask (legs, antennae) are not refined
  // photometrically but move from the part's axis, where silhouette
  // matching puts them, to its surface modelled as a round tube
  // (thin_part_depth.h; 0 = off) (docs/tuning.md:
  // DaisyMvsOptions::thin_part_max_half_width).
  double thin_part_max_half_width = 1.2;

  // Compare only the descriptor histograms whose grid point lies inside the
  // reference view's mask (Tola et al. mask the descriptor at occlusions):
  // around a leg or antenna the background's histograms would otherwise
  // decide the match. Pixels with fewer than 9 of the 25 inside use all.
  bool mask_descriptor_histograms = true;

  // The visual hull bounds the depth search (SearchCarving in
  // epipolar_matcher.h): a sample is compared only when its point projects
  // into the dilated masks of all but search_carving_misses of
  // search_carving_views views chosen about 90 degrees from the reference
  // (0 = off: the whole bounding sphere, as the paper). Recovers thin parts
  // and wings (docs/tuning.md: DaisyMvsOptions::search_carving_views).
  int search_carving_views = 4;
  int search_carving_misses = 1;

  // Score S = exp(-||d_i - d_j||^2 / sigma), descriptors of unit histograms.
  double score_sigma = 4.0;
  // Accept the best depth only if S_best / S_second exceeds this (paper).
  double ratio_threshold = 1.25;
  // The second best is searched outside this many samples around the best.
  int second_best_exclusion = 3;

  // Two depths of one pixel agree when they differ by at most this many
  // ground pixels (the pixel's footprint at its depth). The paper's 5%
  // relative error is far too loose at macro scale (7.5 mm at 150 mm).
  double consistency_ground_px = 3.0;
  // A depth is kept when at least this many neighbour pairs (itself
  // included) agree on it. num_neighbours (4) reproduces the paper's C = 3
  // (the three other pairs all agree).
  int min_consistent_pairs = 2;

  // Cross-view consistency and averaging (depth_consistency.h): the depth
  // maps of cross_view_neighbours views (0: the views matched with), seeing
  // the scene centre at most cross_view_max_angle_deg from the reference,
  // are read where each depth's point projects (interpolated), those within
  // cross_view_ground_px ground pixels agree, and a depth is replaced by the
  // median of itself and the agreeing ones when cross_view_average is set;
  // it is removed when fewer than cross_view_min_views agree (0 = never).
  // Averaging over a wide ring of views lowers the noise; removal costs
  // completeness (docs/tuning.md: DaisyMvsOptions::cross_view_*).
  int cross_view_min_views = 0;
  double cross_view_ground_px = 3.0;
  bool cross_view_average = true;
  int cross_view_neighbours = 30;
  double cross_view_max_angle_deg = 90.0;

  // Masks are dilated by this many pixels before matching and filtering, so
  // that thin parts at a mask's edge survive.
  int mask_dilation_px = 3;
  // A fused point must project inside the (dilated) mask of every view that
  // sees it, except at most this many (0 = the paper's strict carving).
  int allowed_mask_misses = 1;

  // Depth range: the scene lies inside this sphere (world units). A radius
  // <= 0 derives it from the sparse points, or else from the cameras.
  double bounding_sphere_radius = 0.0;
  double bounding_sphere_centre[3] = {0.0, 0.0, 0.0};

  // Memory for cached dense descriptors of the views in flight; views are
  // evicted least recently used first (a 5 MP view at 25% mask ~ 0.3 GB).
  double descriptor_cache_gb = 3.0;

  bool Check(std::string* error) const;
  // Every option a view's depth map depends on (not the cross-view filter,
  // the carving or the cache), as text: stored depth maps are reused only
  // under the same fingerprint. A new matching option must be added here.
  std::string MatchingFingerprint() const;
};

// Its fields, declared once (core/option_set.h): the flags of `ento3d
// densify` and the bench programs, their rig.yaml keys and their ranges.
// bounding_sphere_centre (an array) is not declared.
void DescribeOptions(OptionSet<DaisyMvsOptions>* set);

}  // namespace ento3d
