// DAISY multi-view stereo: per-view depth maps by descriptor matching along
// epipolar lines, multi-view consistency, mask-based outlier removal and
// fusion into one coloured cloud with normals.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "core/point_cloud.h"
#include "daisy_mvs/mvs_options.h"
#include "daisy_mvs/mvs_view.h"
#include "daisy_mvs/view_depth.h"
#include "daisy_mvs/view_depth_store.h"

namespace ento3d {

struct DaisyMvsSummary {
  int views = 0;
  int views_with_depth = 0;
  int daisy_radius = 0;   // the descriptor radius used (px)
  int matched_views = 0;  // reference views matched in this run
  int reused_views = 0;   // reference views whose stored depth was current
  bool partial = false;   // a run over part of the views: nothing fused
  std::vector<std::string> warnings;  // one per skipped view, naming it
  long matched_pixels = 0;            // reference pixels tried, all pairs
  long accepted_pair_depths = 0;      // passed the ratio test
  long descriptor_comparisons = 0;
  long carved_samples = 0;           // outside the hull (search_carving_views)
  long consistent_depths = 0;        // passed the consistency test
  long photometrically_refined = 0;  // then moved by NCC refinement
  long thin_part_depths = 0;         // or moved to a thin part's surface (tube)
  long removed_by_cross_view = 0;    // then failed the cross-view test
  long fused_points = 0;
  long removed_by_masks = 0;
  double seconds_descriptors = 0;
  double seconds_matching = 0;
  double seconds_consistency = 0;
  double seconds_refinement = 0;
  double seconds_fusion = 0;
  double seconds_total = 0;
  double peak_descriptor_gb = 0;
  BoundingSphere sphere;

  // A readable multi-line report.
  std::string Report() const;
};

struct DaisyMvsResult {
  std::vector<ViewDepth> depths;  // one per input view (empty when skipped)
  PointCloud fused;               // world coordinates, colours, normals
  DaisyMvsSummary summary;
};

// How one run shares the matching with others: through stored per-view
// depth maps, and by matching only a range of the reference views.
struct DaisyMvsRun {
  // Per-view depths are looked up here before matching (unless `fresh`) and
  // stored after; null: neither.
  const ViewDepthStore* store = nullptr;
  bool fresh = false;
  // Match only reference views [first_view, end_view) (indices into the
  // views; end_view -1 = all). A run over part of the views needs a store:
  // it stores its views' depths and stops, without the cross-view filter
  // or fusion, which a last run over all views does from the stored maps.
  int first_view = 0;
  int end_view = -1;
};

// `sparse_points` (may be empty) bound the depth range when the options give
// no bounding sphere. Throws OptionError for bad options; bad views (no
// neighbours, empty mask, empty depth range) are skipped with a warning.
DaisyMvsResult RunDaisyMvs(
    const std::vector<MvsView>& views, const DaisyMvsOptions& options,
    const std::vector<Eigen::Vector3d>& sparse_points = {},
    const DaisyMvsRun& run = {});

// Fuses per-view depth maps (as RunDaisyMvs returns them) into one cloud,
// keeping points inside the dilated masks of all views but
// options.allowed_mask_misses; to compare carvings without matching again.
PointCloud FuseViewDepths(const std::vector<MvsView>& views,
                          const std::vector<ViewDepth>& depths,
                          const DaisyMvsOptions& options,
                          long* removed_by_masks = nullptr);

// Writes dense/depth/NAME.pfm, dense/confidence/NAME.pfm,
// dense/normal/NAME.pfm, dense/depth_preview/NAME.png and dense/fused.ply
// under `dense_dir`, atomically; and the same maps in COLMAP's format as
// stereo/{depth_maps,normal_maps,confidence_maps}/IMAGE.geometric.bin with
// stereo/fusion.cfg, so that with sparse/ and images/ beside them (the
// caller's job) `dense_dir` is a workspace for `colmap stereo_fusion`.
void WriteDaisyMvsResult(const DaisyMvsResult& result,
                         const std::vector<MvsView>& views,
                         const std::filesystem::path& dense_dir);

}  // namespace ento3d
