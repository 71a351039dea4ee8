// `ento3d refine`'s COLMAP side: the rig's analytic poses as priors in a
// COLMAP project, features inside the masks, matches between rig
// neighbours, then rounds of triangulation from the poses and bundle
// adjustment (colmap's bundle_adjuster, or an adjuster the caller passes,
// e.g. sfm's rig-model adjustment), aligned back onto the prior centres so
// the result stays in millimetres, and written to FOLDER/sparse/.
//
// Why rounds: with the default 4-pixel thresholds a triangulation from
// poses that are 1 degree off keeps few points and nothing then holds a
// view near its prior; a first, loose triangulation (about 40 px) gives
// the adjustment enough tracks to pull the poses in, after which the
// default thresholds re-triangulate cleanly (--clear_points 1).
//
// A folder without rig.yaml refines given poses instead (e.g. Middlebury's
// calibration imported into FOLDER/sparse): the project is exported from
// that model, and each image is matched with the images whose prior viewing
// directions are nearest (prior_pairs.h).
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "colmap_bridge/colmap_runner.h"
#include "colmap_bridge/model_io.h"
#include "colmap_bridge/prior_pairs.h"
#include "colmap_bridge/rig_pairs.h"
#include "core/option_set.h"
#include "core/reconstruction.h"
#include "core/rig_model.h"

namespace ento3d {

// colmap feature_extractor and matches_importer settings. The defaults are
// denser than colmap's own: a small masked specimen gives few keypoints.
struct ColmapFeatureOptions {
  // SIFT peak threshold (colmap's default 0.00667); lower finds more.
  double peak_threshold = 0.004;
  // Upright features: the rig's camera roll is known, so orientation
  // invariance only costs distinctiveness.
  bool upright = true;
  // Most features per image (colmap's default 8192).
  int max_num_features = 16384;
  // -1 also searches the doubled image (the fine end).
  int first_octave = -1;
  int num_octaves = 4;
  // Epipolar-guided matching after the geometric verification.
  bool guided_matching = false;
  // Largest epipolar error of a verified match, pixels (colmap's default 4).
  double max_match_error_px = 4.0;
  // Threads of colmap's extractor and matcher (-1: all cores).
  int num_threads = -1;

  bool Check(std::string* error) const;
};

// Its settings, declared once (core/option_set.h): the flags of `ento3d
// refine`, its rig.yaml keys and its ranges.
void DescribeOptions(OptionSet<ColmapFeatureOptions>* set);

struct ColmapRefineOptions {
  ColmapRunnerOptions runner;
  ColmapFeatureOptions features;
  RigPairOptions pairs;
  // Without a rig: which images are matched (pairs.exhaustive still
  // matches all).
  PriorPairOptions prior_pairs;
  // Without a rig: the model of prior poses; empty takes FOLDER/sparse, or
  // FOLDER/colmap/sparse/0 when FOLDER/sparse is an earlier refinement.
  std::filesystem::path priors;
  // Without a rig: the priors' standard deviations (rig.yaml's otherwise),
  // for flagging views that moved far; in the priors' units.
  RigUncertainty uncertainty;
  // Keep the features and matches of an earlier run when FOLDER/colmap's
  // database already has them (only the triangulation and adjustment run).
  bool reuse_matches = false;
  // Rounds of point_triangulator + adjustment (1 = colmap run naively).
  int rounds = 3;
  // Reprojection thresholds of the first round's triangulation, pixels
  // (0 keeps colmap's 4 px defaults in every round).
  double first_round_max_error_px = 40.0;
  // What colmap's bundle_adjuster refines besides the poses.
  bool refine_focal_length = true;
  bool refine_principal_point = false;
  bool refine_extra_params = false;
  // A view whose verified matches sum to fewer inliers than this is named
  // as weak in the summary (and excluded when it has no point at all).
  int min_view_inliers = 50;
  // Views that moved more than this many prior standard deviations
  // (rig.yaml "uncertainty") are flagged as suspicious.
  double flag_sigmas = 3.0;
  // When more than this fraction of the views is suspicious, the result is
  // refused (an Error, sparse/ left as it was) rather than handed to
  // densify: colmap's adjuster, which nothing holds near the priors, can
  // drift by tens of degrees on weak tracks. 1 disables the check.
  double max_suspicious_fraction = 0.5;
  // Similarity-align the result onto the prior camera centres (keeps the
  // world in the rig's millimetres).
  bool align_to_priors = true;
  // Format of FOLDER/sparse/.
  ModelFormat output_format = ModelFormat::kBinary;
  // Name of the refiner for the summary ("colmap", "rig", "prior").
  std::string refiner_name = "colmap";

  bool Check(std::string* error) const;
};

// Its settings, declared once (core/option_set.h): the flags of `ento3d
// refine`, its rig.yaml keys and its ranges, the nested structs' included
// (priors, uncertainty and refiner_name are not declared: a path, rig.yaml's
// own section and the command's --refiner).
void DescribeOptions(OptionSet<ColmapRefineOptions>* set);

// Replaces colmap's bundle_adjuster in each round: adjusts the poses,
// camera and points of the triangulated model in place and returns a
// report (one or more lines) for the log and the summary.
using ReconstructionAdjuster =
    std::function<std::string(int round, Reconstruction* reconstruction)>;

struct ViewPoseChange {
  std::string name;
  double rotation_deg = 0;  // refined rotation against the prior
  double centre_mm = 0;     // refined centre against the prior
  long observations = 0;    // observations in the final model
  bool suspicious = false;  // moved more than flag_sigmas priors' sigmas
};

struct ColmapRefineSummary {
  std::string refiner;
  std::filesystem::path project;  // FOLDER/colmap
  std::filesystem::path output;   // FOLDER/sparse
  size_t num_images = 0;
  size_t listed_pairs = 0;    // pairs given to matches_importer
  size_t verified_pairs = 0;  // pairs with a verified two-view geometry
  long median_view_inliers = 0;
  std::vector<std::string> weak_views;  // fewer than min_view_inliers
  size_t first_round_points = 0;        // triangulated from the priors
  size_t final_points = 0;
  long final_observations = 0;
  // Mean reprojection error of the first triangulation from the priors, and
  // of the final model, pixels.
  double reprojection_before_px = 0;
  double reprojection_after_px = 0;
  std::vector<ViewPoseChange> changes;        // per view, in image order
  std::vector<std::string> suspicious_views;  // moved far from the prior
  std::vector<std::string> unobserved_views;  // no point in the final model
  double alignment_scale = 1.0;  // applied to land on the prior centres
  double alignment_rms_mm = 0;   // centres after alignment vs priors
  std::vector<std::string> adjuster_reports;  // one per round
  // Why the rounds stopped before options.rounds, or empty.
  std::string stopped_early;
  std::vector<ColmapRunSummary> steps;  // every colmap run
  double seconds = 0;

  // A few lines for a person.
  std::string Report() const;
  // The whole summary as JSON (FOLDER/sparse/refine_summary.json).
  std::string ToJson() const;
};

// Writes FOLDER/colmap/ (export with the rig priors, or the prior model
// without rig.yaml), extracts features with
// the masks and a single fixed camera, and matches the rig's neighbour
// pairs, unless options.reuse_matches and the database has them. Logs go to
// FOLDER/colmap/logs/. Fills the matching fields of `summary`. Throws
// FileError when colmap is missing, Error naming the step and log when a
// colmap step fails or nothing matched.
void PrepareColmapMatches(const std::filesystem::path& specimen,
                          const ColmapRefineOptions& options,
                          ColmapRefineSummary* summary);

// The whole refinement: PrepareColmapMatches, the rounds, the alignment,
// and FOLDER/sparse/ (model and refine_summary.json) replaced as a whole.
// `adjuster` empty runs colmap's bundle_adjuster.
ColmapRefineSummary RefineWithColmap(
    const std::filesystem::path& specimen, const ColmapRefineOptions& options,
    const ReconstructionAdjuster& adjuster = {});

// `colmap mapper` from the matches alone, ignoring the priors (intrinsics
// held at the priors'), the largest model aligned onto the prior centres.
// For comparison: a refinement from the priors must beat it. Writes under
// FOLDER/colmap/mapper/, not FOLDER/sparse/. Needs PrepareColmapMatches
// first.
Reconstruction MapWithoutPriors(const std::filesystem::path& specimen,
                                const ColmapRefineOptions& options,
                                ColmapRefineSummary* summary);

// Pose changes of `refined` against `priors` (matched by name), flagged
// against the rig's uncertainty times flag_sigmas.
std::vector<ViewPoseChange> ComparePosesWithPriors(
    const Reconstruction& refined, const Reconstruction& priors,
    const RigUncertainty& uncertainty, double flag_sigmas);

// The similarity that maps `model`'s camera centres onto those of the
// same-named images in `priors` (at least 3), applied to `model`; returns
// the RMS distance after alignment in the priors' units.
double AlignOntoPriorCentres(const Reconstruction& priors,
                             Reconstruction* model, Sim3* applied = nullptr);

// Writes a model folder as a whole: into a temporary sibling first, then
// swapped in, so a reader never sees half an old and half a new model.
// `extra_files` (name -> contents) go into the folder too.
void ReplaceModelFolder(
    const std::filesystem::path& folder, const Reconstruction& model,
    ModelFormat format,
    const std::vector<std::pair<std::string, std::string>>& extra_files = {});

}  // namespace ento3d
