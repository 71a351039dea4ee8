// Which image pairs to match: the next `window` images of each (a
// sequence), optionally the ends of a closed ring, and optionally the
// partners a cheap preselection finds among all pairs by matching only the
// strongest few features of each image (so that revisits and unordered
// sets are matched without the cost of exhaustive matching).
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "sfm/feature_detection.h"
#include "sfm/feature_matching.h"

namespace ento3d {

struct PairSelectionOptions {
  // Each image with this many following ones (0: none).
  int window = 4;
  // Also the first `window` with the last `window` images.
  bool close_loop = false;
  // Per image, the best partners by preselection (0: no preselection).
  int preselect_partners = 0;
  // Strongest features per image the preselection matches.
  int preselect_features = 256;
  // Fewest preselection matches a partner needs.
  int preselect_min_matches = 12;
  bool Check(std::string* error) const;
};

// Pairs (a < b), sorted, without repeats. `features` must be sorted by
// decreasing response (DetectFeatures returns them so).
std::vector<std::pair<int, int>> SelectPairs(
    const std::vector<ImageFeatures>& features,
    const PairSelectionOptions& options);

}  // namespace ento3d
