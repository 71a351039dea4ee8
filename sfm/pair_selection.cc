#include "sfm/pair_selection.h"

#include <algorithm>
#include <set>

#include "core/error.h"

namespace ento3d {

bool PairSelectionOptions::Check(std::string* error) const {
  if (window < 0 || preselect_partners < 0 || preselect_features < 8 ||
      preselect_min_matches < 1) {
    *error = StrCat("pair selection: window ", window, " and partners ",
                    preselect_partners, " must be >= 0, features ",
                    preselect_features, " >= 8, min matches ",
                    preselect_min_matches, " >= 1");
    return false;
  }
  if (window == 0 && preselect_partners == 0) {
    *error = "pair selection: give a match window or preselection partners";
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
  if (options.close_loop) {
    for (int a = 0; a < std::min(n, options.window); ++a)
      for (int b = std::max(a + 1, n - options.window); b < n; ++b)
        pairs.emplace(a, b);
  }
  if (options.preselect_partners > 0) {
    std::vector<cv::Mat> strongest(n);
    for (int i = 0; i < n; ++i)
      strongest[i] = features[i].descriptors.rowRange(
          0,
          std::min(features[i].descriptors.rows, options.preselect_features));
    // score[a][b]: cheap matches between a and b.
    std::vector<std::vector<int>> score(n, std::vector<int>(n, 0));
    MatchOptions cheap;
    for (int a = 0; a < n; ++a)
      for (int b = a + 1; b < n; ++b)
        score[a][b] = score[b][a] = static_cast<int>(
            MatchDescriptors(strongest[a], strongest[b], cheap).size());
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

}  // namespace ento3d
