// Incremental structure from motion over an image queue (the UAV paper's
// scheme): an initial pair from an essential matrix, then, one at a time,
// the unregistered image that sees the most reconstructed points (the next
// one of the sequence, in a sequence) registered by PnP from at least
// `min_common_points` of them, new points triangulated, and a weighted
// bundle adjustment (Ceres) over the last m registered images every k new
// ones; global adjustments that also refine the intrinsics run as the
// part grows and end it. When the sequence breaks (no image can be registered),
// the part is closed and a new one starts from the first image left, so a
// broken sequence yields its reconstructed parts.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "core/camera.h"
#include "core/option_set.h"
#include "core/reconstruction.h"
#include "core/types.h"

namespace ento3d {

// One image of the sequence, as the SfM sees it.
struct SfmView {
  std::string name;
  // Feature positions in pixels (COLMAP convention: pixel centres at +0.5).
  std::vector<Eigen::Vector2d> keypoints;
  // Per point: the detector's scale relative to the finest (>= 1); the
  // adjustment weights residuals by it (ImageQueueSfmOptions::
  // scale_weight_exponent). Empty: all 1.
  std::vector<double> scales;
  // Per point colour (RGB); empty: grey.
  std::vector<Vector3ub> colors;
};

// Geometrically verified matches between views `a` < `b` (indices into the
// view list), as (point in a, point in b).
struct SfmPairMatches {
  int a = 0;
  int b = 0;
  std::vector<std::pair<int, int>> matches;
};

struct ImageQueueSfmOptions {
  // m: images in the local adjustment's queue.
  int queue_size = 15;
  // k: new registrations between local adjustments (the queue's advance).
  int queue_step = 6;
  // Fewest reconstructed points a new image must see to be registered.
  int min_common_points = 15;
  // The initial pair is the first image left and the partner, among its
  // `init_max_partners` next images with verified matches, that gives the
  // most points with enough parallax.
  int init_max_partners = 6;
  // Median triangulation angle the initial pair needs (degrees).
  double init_min_angle_deg = 2.0;
  // RANSAC threshold of the initial pair's essential matrix (pixels). Tight:
  // a loose one lets the depth-reversed (Necker) solution win on a narrow
  // field of view (docs/tuning.md: ImageQueueSfmOptions::init_max_error_px).
  double init_max_error_px = 1.0;
  // Observations above this reprojection error (pixels) are not used. 2
  // rather than COLMAP's 4: near-miss matches would pull on the poses
  // (docs/tuning.md: ImageQueueSfmOptions::max_reprojection_px).
  double max_reprojection_px = 2.0;
  // RANSAC threshold of a new image's PnP (pixels): early in a part the
  // poses and intrinsics leave true observations farther off.
  double registration_max_error_px = 4.0;
  // Points seen under a smaller angle are not triangulated (degrees).
  double min_triangulation_angle_deg = 1.0;
  // Candidates (most visible points first) tried in a round before the
  // part counts as finished and a new one starts.
  int candidates_per_round = 3;
  // Refine the focal length / distortion in the global adjustment.
  bool refine_focal_length = true;
  bool refine_extra_params = true;
  // Each residual is weighted by the feature's detection scale (relative to
  // the image's finest) to the power -exponent: a feature's position is
  // only as precise as its scale, and SIFT's error grows in proportion.
  // 0: all residuals weigh the same (docs/tuning.md:
  // ImageQueueSfmOptions::scale_weight_exponent).
  double scale_weight_exponent = 1.0;
  // Robust loss of the adjustments ("cauchy", "huber", "none") and scale.
  std::string loss = "cauchy";
  double loss_scale_px = 2.0;
  // A global adjustment (intrinsics included) runs whenever the part has
  // grown by this factor since the last one (from 8 images on; 0: only at
  // the end), and `final_rounds` of global adjustment and triangulation end
  // each part. 1.6 rather than COLMAP's 1.1-1.3: with 8000 features per
  // image the global adjustments dominate the mapper's time (docs/tuning.md:
  // ImageQueueSfmOptions::global_growth_ratio).
  double global_growth_ratio = 1.6;
  int final_rounds = 2;
  // Local adjustments and the global ones while the part grows stop when
  // an iteration changes the cost by less than this share of it; their
  // poses are refined again later, so they need not converge as tightly
  // as the final adjustments (1e-10).
  double intermediate_function_tolerance = 1e-4;
  // The same for the final adjustments. 1e-6 rather than 1e-10: half the
  // mapper's time for the same model (docs/tuning.md:
  // ImageQueueSfmOptions::final_function_tolerance).
  double final_function_tolerance = 1e-6;
  // Solver iterations of a local and of the global adjustment.
  int local_iterations = 20;
  int global_iterations = 50;
  // Ceres threads.
  int num_threads = 2;
  // Parts with fewer registered images are dropped.
  int min_part_images = 3;

  bool Check(std::string* error) const;
};

// Its fields, declared once (core/option_set.h): the flags of `ento3d
// sfm` and usfm_bench.
void DescribeOptions(OptionSet<ImageQueueSfmOptions>* set);

struct SfmPart {
  std::string name;               // "0", "1", ... in sequence order
  Reconstruction reconstruction;  // camera 1; image ids = view index + 1
  std::string first_image, last_image;
};

struct ImageQueueSfmSummary {
  std::vector<SfmPart> parts;
  std::vector<std::string> unregistered;  // views in no part
  long tracks = 0;                        // feature tracks (length >= 2)
  long refused_track_matches = 0;         // see FeatureTracks::refused_matches
  int local_adjustments = 0;
  int global_adjustments = 0;
  long solver_iterations = 0;     // over all adjustments
  double adjustment_seconds = 0;  // in the solver, over all adjustments
  double seconds = 0;
};

// Throws OptionError for bad options or a bad camera, Error when the views
// and matches disagree (index out of range) or there are fewer than 2 views.
ImageQueueSfmSummary RunImageQueueSfm(const Camera& camera,
                                      const std::vector<SfmView>& views,
                                      const std::vector<SfmPairMatches>& pairs,
                                      const ImageQueueSfmOptions& options);

}  // namespace ento3d
