#include "sfm/pair_selection.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include <Eigen/Geometry>

#include "core/error.h"

namespace ento3d {

void DescribeOptions(OptionSet<PairSelectionOptions>* set) {
  using O = PairSelectionOptions;
  set->Add("match-window", &O::window,
           "Each image is matched with this many following ones (images)")
      .AtLeast(0);
  set->Add("close-loop", &O::close_loop,
           "Also match the last images with the first (rings)");
  set->Add("quadratic-overlap", &O::quadratic_overlap,
           "Also match each image with those 2^k after it beyond the "
           "window (16, 32, 64, ...), as COLMAP's sequential matcher");
  set->Add("partners", &O::preselect_partners,
           "Also match each image with its N best partners found by "
           "matching the finest features of all pairs (0: off)")
      .AtLeast(0);
  set->Add("preselect-features", &O::preselect_features,
           "Features per image the partner preselection matches")
      .AtLeast(8);
  set->Add("preselect-finest", &O::preselect_finest,
           "The preselection matches the finest-scale features rather than "
           "the strongest");
  set->Add("preselect-min-matches", &O::preselect_min_matches,
           "Fewest preselection matches a partner needs")
      .AtLeast(1);
}

bool PairSelectionOptions::Check(std::string* error) const {
  if (!CheckDeclaredRanges(*this, error)) return false;
  if (window == 0 && preselect_partners == 0) {
    *error =
        "match-window = 0, partners = 0: give a match window or "
        "preselection partners";
    return false;
  }
  return true;
}

std::vector<std::pair<int, int>> SelectPairs(
    const std::vector<ImageFeatures>& features,
    const PairSelectionOptions& options) {
  std::string error;
  Require<OptionError>(options.Check(&error), error);
  const int n = static_cast<int>(features.size());
  std::set<std::pair<int, int>> pairs;
  for (int a = 0; a < n; ++a)
    for (int b = a + 1; b <= std::min(n - 1, a + options.window); ++b)
      pairs.emplace(a, b);
  if (options.quadratic_overlap && options.window > 0) {
    for (int a = 0; a < n; ++a)
      for (long gap = 1; a + gap < n; gap *= 2)
        if (gap > options.window) pairs.emplace(a, static_cast<int>(a + gap));
  }
  if (options.close_loop) {
    for (int a = 0; a < std::min(n, options.window); ++a)
      for (int b = std::max(a + 1, n - options.window); b < n; ++b)
        pairs.emplace(a, b);
  }
  if (options.preselect_partners > 0) {
    // Per image, the rows the preselection matches.
    std::vector<cv::Mat> preselected(n);
    for (int i = 0; i < n; ++i) {
      const cv::Mat& rows = features[i].descriptors;
      const int kept = std::min(rows.rows, options.preselect_features);
      if (!options.preselect_finest) {
        preselected[i] = rows.rowRange(0, kept);
        continue;
      }
      preselected[i] = RowsInOrder(
          rows, KeypointOrder(
                    features[i].keypoints,
                    [](const cv::KeyPoint& x, const cv::KeyPoint& y) {
                      return x.size < y.size;
                    },
                    kept));
    }
    // score[a][b]: cheap matches between a and b.
    std::vector<std::vector<int>> score(n, std::vector<int>(n, 0));
    MatchOptions cheap;
    for (int a = 0; a < n; ++a)
      for (int b = a + 1; b < n; ++b)
        score[a][b] = score[b][a] = static_cast<int>(
            MatchDescriptors(preselected[a], preselected[b], cheap).size());
    for (int a = 0; a < n; ++a) {
      std::vector<std::pair<int, int>> ranked;  // (-score, b)
      for (int b = 0; b < n; ++b)
        if (b != a && score[a][b] >= options.preselect_min_matches)
          ranked.emplace_back(-score[a][b], b);
      std::sort(ranked.begin(), ranked.end());
      for (int k = 0;
           k < std::min<int>(options.preselect_partners, ranked.size()); ++k) {
        const int b = ranked[k].second;
        pairs.emplace(std::min(a, b), std::max(a, b));
      }
    }
  }
  return {pairs.begin(), pairs.end()};
}

void DescribeOptions(OptionSet<PairConsistencyOptions>* set) {
  using O = PairConsistencyOptions;
  set->Add("max-loop-deg", &O::max_loop_deg,
           "A triangle of pairs is consistent when its composed rotation is "
           "within this angle of the identity, degrees")
      .Above(0)
      .Below(180);
  set->Add("min-unchecked-inliers", &O::min_unchecked_inliers,
           "Fewest inliers to keep a pair in no triangle")
      .AtLeast(0);
}

bool PairConsistencyOptions::Check(std::string* error) const {
  return CheckDeclaredRanges(*this, error);
}

std::vector<bool> ConsistentPairs(const std::vector<PairGeometry>& pairs,
                                  const PairConsistencyOptions& options) {
  std::string error;
  Require<OptionError>(options.Check(&error), error);
  // to[a][b]: rotation from a's frame to b's, both directions.
  std::map<int, std::map<int, Eigen::Matrix3d>> to;
  for (const PairGeometry& p : pairs) {
    Require(p.a != p.b, "pair loop check: pair of view ", p.a, " with itself");
    to[p.a][p.b] = p.b_from_a;
    to[p.b][p.a] = p.b_from_a.transpose();
  }
  const double max_angle = options.max_loop_deg * M_PI / 180.0;
  std::vector<bool> keep(pairs.size(), false);
  for (size_t k = 0; k < pairs.size(); ++k) {
    const PairGeometry& p = pairs[k];
    const auto& from_a = to[p.a];
    const auto& from_b = to[p.b];
    bool in_triangle = false;
    for (const auto& [c, c_from_a] : from_a) {
      const auto bc = from_b.find(c);
      if (c == p.b || bc == from_b.end()) continue;
      in_triangle = true;
      // a -> b -> c should equal a -> c.
      const Eigen::Matrix3d loop =
          c_from_a.transpose() * bc->second * p.b_from_a;
      const double angle = Eigen::AngleAxisd(loop).angle();
      if (std::abs(angle) <= max_angle) {
        keep[k] = true;
        break;
      }
    }
    if (!in_triangle) keep[k] = p.inliers >= options.min_unchecked_inliers;
  }
  return keep;
}

}  // namespace ento3d
