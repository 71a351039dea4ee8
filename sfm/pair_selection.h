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

#include "sfm/feature_detection.h"
#include "sfm/feature_matching.h"

namespace ento3d {

struct PairSelectionOptions {
  // Each image with this many following ones (0: none). 10, as COLMAP's
  // sequential matcher: on the synthetic orbit (3 degrees a step) tracks
  // seen over a wider baseline took the mean rotation error from 0.011 to
  // 0.007 degrees against window 4, for 2.3x the matching time.
  int window = 10;
  // Also the first `window` with the last `window` images.
  bool close_loop = false;
  // Also each image with those 2^k after it beyond the window (16, 32, 64,
  // ... for a window of 10), as COLMAP's sequential matcher's quadratic
  // overlap: points followed over a longer baseline make longer tracks.
  // Mean rotation errors (degrees, usfm_bench --guess-focal, with / without):
  // over-flight ovfB over RANSAC seeds 0-3 (--ransac-seed) 0.0173 / 0.0197,
  // 0.0203 / 0.0232, 0.0189 / 0.0211, 0.0208 / 0.0228; ovfS5 0.0124 /
  // 0.0136, ovfA 0.0094 / 0.0090; orbits seqA 0.0046 / 0.0051, seqB 0.0095
  // / 0.0106, seqC 0.0082 / 0.0066. ovfB: 1267 verified pairs against 1166.
  bool quadratic_overlap = true;
  // Per image, the best partners by preselection (0: no preselection).
  // These pairs close loops (an orbit's end with its start) and join the
  // strips of an over-flight, which a window alone never matches. Mean
  // rotation error (usfm_bench --guess-focal, 0 -> 6 partners, degrees):
  // orbits seqA 0.0093 -> 0.0051, seqB 0.0087 -> 0.0109, seqC 0.0107 ->
  // 0.0086; the two-strip over-flight ovfA 0.0590 -> 0.0269. 12 rather
  // than 6: the extra pairs (across an over-flight's strips, among others)
  // hold down the bowl that a self-calibrated radial distortion lets
  // parallel strips bend into (with it held at its true 0, ovfS7 gives
  // 0.0094). 6 -> 12: over-flights ovfS7 0.0268 -> 0.0184, ovfB 0.0173 ->
  // 0.0147, ovfS5 0.0124 -> 0.0115, ovfA 0.0094 -> 0.0111; orbits seqB
  // 0.0095 -> 0.0092, seqC 0.0082 -> 0.0074, seqA 0.0046 -> 0.0047.
  int preselect_partners = 12;
  // Features per image the preselection matches.
  int preselect_features = 256;
  // ... those of the finest detection scale (smallest `size`) rather than
  // the strongest: COLMAP's feature order (finest octave first) gave more
  // verified pairs on the over-flight ovfB (1175 against 1144 with the
  // same features reversed). Mean rotation errors (degrees, usfm_bench
  // --guess-focal, one run each, finest against strongest): over-flights
  // ovfB 0.0197 / 0.0268 (1167 against 1143 verified pairs), ovfA 0.0090
  // / 0.0086; orbits seqA 0.0051 / 0.0052, seqB 0.0106 / 0.0106, seqC
  // 0.0066 / 0.0067.
  bool preselect_finest = true;
  // Fewest preselection matches a partner needs.
  int preselect_min_matches = 12;
  bool Check(std::string* error) const;
};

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
  // Loose on purpose: with a narrow field of view, rotations from essential
  // matrices of right pairs are off by up to ~30 degrees now and then
  // (templeRing), and dropping right pairs (above all loop closures) costs
  // more accuracy than it gains; pairs matched on repeated texture are off
  // by far more, or lie in no triangle and are weak.
  double max_loop_deg = 25.0;
  // A pair in no triangle cannot be checked; it is kept only with this many
  // inliers (weak unchecked pairs are mostly chance matches).
  int min_unchecked_inliers = 40;
  bool Check(std::string* error) const;
};

// Per pair, whether to keep it: a pair in at least one triangle is kept
// when one of its triangles is consistent (a wrong pair spoils all of its
// triangles, a right one only those with a wrong pair); a pair in none
// needs min_unchecked_inliers. Pairs must be distinct with a != b.
std::vector<bool> ConsistentPairs(const std::vector<PairGeometry>& pairs,
                                  const PairConsistencyOptions& options);

}  // namespace ento3d
