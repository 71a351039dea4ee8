// Structure from motion of an image sequence from its files: checks the
// input, selects key images, detects and matches features between nearby
// key images, verifies the matches and runs the image-queue SfM.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "core/camera.h"
#include "core/option_set.h"
#include "sfm/block_matching.h"
#include "sfm/feature_detection.h"
#include "sfm/feature_matching.h"
#include "sfm/image_queue_sfm.h"
#include "sfm/key_images.h"
#include "sfm/klt_matching.h"
#include "sfm/pair_selection.h"
#include "sfm/principal_component_points.h"

namespace ento3d {

struct SequenceSfmOptions {
  FeatureOptions features;  // detector and descriptors
  MatchOptions matching;    // ratio test, mutual check
  // Match consecutive key images by KLT tracking (klt_matching.h) instead
  // of descriptors, for video-like sequences with small motion between
  // frames; other pairs, and consecutive ones too few points track, by
  // descriptors.
  bool track_consecutive = false;
  KltMatchOptions klt;
  // Or match them by block matching (SAD, block_matching.h), for short
  // baselines; the same fallback to descriptors. Not with track_consecutive.
  bool block_match_consecutive = false;
  BlockMatchOptions blocks;
  VerifyOptions verify;      // E / F RANSAC
  ImageQueueSfmOptions sfm;  // queue, registration, adjustment
  KeyImageOptions key_images;
  // Select key images first (for dense video-like sequences).
  bool select_key_images = false;
  // Flow of principal component points, for key_images.method =
  // kPrincipalComponentPoints (features are then detected on every frame).
  PcpFlowOptions pcp;
  // Which key image pairs are matched.
  PairSelectionOptions pairs;
  // Drop verified pairs whose relative rotation no loop of pairs confirms
  // (repeated or symmetric texture, e.g. opposite sides of a ring).
  bool check_pair_loops = true;
  PairConsistencyOptions pair_loops;
  // When the sequence breaks into parts (or leaves images out) and no
  // preselection ran (pairs.preselect_partners = 0), each image is matched
  // with its this many best partners among all images (found by the cheap
  // preselection) and the parts are built again: parts that are apart only
  // in sequence order (images shot out of order, a revisit) join. 0: off.
  int reconnect_partners = 6;
  // Focal length guess in pixels when `camera` is not given: this factor
  // times the larger image side.
  double focal_guess_factor = 1.2;
  bool Check(std::string* error) const;
};

// Its fields, declared once (core/option_set.h): the flags of `ento3d
// sfm` and usfm_bench.
void DescribeOptions(OptionSet<SequenceSfmOptions>* set);

struct SequenceSfmSummary {
  ImageQueueSfmSummary sfm;
  std::vector<std::string> key_images;
  std::vector<std::string> skipped_images;    // not key images
  std::vector<std::string> duplicate_images;  // identical to an earlier one
  long features = 0;          // over all key images (kept for matching)
  long verified_matches = 0;  // over all pairs
  int verified_pairs = 0;
  int tried_pairs = 0;
  int inconsistent_pairs = 0;  // verified but dropped by the loop check
  double feature_seconds = 0, matching_seconds = 0, sfm_seconds = 0;
  double key_image_seconds = 0;  // choosing the key images
};

// `images` are the files in sequence order; names in the result are their
// paths relative to `image_root`. `camera` (model and parameters, any id)
// is the starting intrinsics; when null a SIMPLE_RADIAL camera with the
// guessed focal length is used. Throws Error naming the files when there
// are fewer than 2 images, or they differ in size, or (after dropping
// duplicates) fewer than 2 remain.
SequenceSfmSummary RunSequenceSfm(
    const std::vector<std::filesystem::path>& images,
    const std::filesystem::path& image_root, const Camera* camera,
    const SequenceSfmOptions& options);

}  // namespace ento3d
