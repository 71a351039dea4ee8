// Which image pairs to match: the next `window` images of each (a
// sequence), optionally the ends of a closed ring, and optionally the
// partners a cheap preselection finds among all pairs by matching only the
// finest (or strongest) few features of each image (so that revisits and
// unordered sets are matched without the cost of exhaustive matching); and,
// after verification, which pairs to trust: loops of relative rotations must
// close, so that pairs matched on repeated or symmetric texture (which pass
// an epipolar check with many inliers) do not tie far-apart views together.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "core/option_set.h"
#include "sfm/feature_detection.h"
#include "sfm/feature_matching.h"

namespace ento3d {

struct PairSelectionOptions {
  // Each image with this many following ones (0: none). 10, as COLMAP's
  // sequential matcher (docs/tuning.md: PairSelectionOptions::window).
  int window = 10;
  // Also the first `window` with the last `window` images.
  bool close_loop = false;
  // Also each image with those 2^k after it beyond the window (16, 32, 64,
  // ... for a window of 10), as COLMAP's sequential matcher's quadratic
  // overlap: points followed over a longer baseline make longer tracks
  // (docs/tuning.md: PairSelectionOptions::quadratic_overlap).
  bool quadratic_overlap = true;
  // Per image, the best partners by preselection (0: no preselection).
  // These pairs close loops (an orbit's end with its start) and join the
  // strips of an over-flight, which a window alone never matches
  // (docs/tuning.md: PairSelectionOptions::preselect_partners).
  int preselect_partners = 12;
  // Features per image the preselection matches.
  int preselect_features = 256;
  // ... those of the finest detection scale (smallest `size`) rather than
  // the strongest, as COLMAP orders its features (docs/tuning.md:
  // PairSelectionOptions::preselect_finest).
  bool preselect_finest = true;
  // Fewest preselection matches a partner needs.
  int preselect_min_matches = 12;
  bool Check(std::string* error) const;
};

// Its fields, declared once (core/option_set.h): the flags of `ento3d
// sfm` and usfm_bench.
void DescribeOptions(OptionSet<PairSelectionOptions>* set);

// Pairs (a < b), sorted, without repeats. Unless preselect_finest,
// `features` must be sorted by decreasing response (DetectFeatures returns
// them so).
std::vector<std::pair<int, int>> SelectPairs(
    const std::vector<ImageFeatures>& features,
    const PairSelectionOptions& options);

// A verified pair as the loop check sees it.
struct PairGeometry {
  int a = 0;
  int b = 0;
  int inliers = 0;
  // Rotation from a's camera frame to b's (from the essential matrix).
  Eigen::Matrix3d b_from_a = Eigen::Matrix3d::Identity();
};

struct PairConsistencyOptions {
  // A triangle of pairs (a, b), (b, c), (a, c) is consistent when its
  // composed rotation is within this angle of the identity (degrees).
  // Loose on purpose: dropping right pairs costs more than wrong ones do
  // (docs/tuning.md: PairConsistencyOptions::max_loop_deg).
  double max_loop_deg = 25.0;
  // A pair in no triangle cannot be checked; it is kept only with this many
  // inliers (weak unchecked pairs are mostly chance matches).
  int min_unchecked_inliers = 40;
  bool Check(std::string* error) const;
};

// Its fields, declared once (core/option_set.h): the flags of `ento3d
// sfm` and usfm_bench.
void DescribeOptions(OptionSet<PairConsistencyOptions>* set);

// Per pair, whether to keep it: a pair in at least one triangle is kept
// when one of its triangles is consistent (a wrong pair spoils all of its
// triangles, a right one only those with a wrong pair); a pair in none
// needs min_unchecked_inliers. Pairs must be distinct with a != b.
std::vector<bool> ConsistentPairs(const std::vector<PairGeometry>& pairs,
                                  const PairConsistencyOptions& options);

}  // namespace ento3d
