#include "colmap_bridge/rig_pairs.h"

#include <cmath>
#include <map>
#include <set>

#include "core/atomic_file.h"
#include "core/error.h"

namespace ento3d {

void DescribeOptions(OptionSet<RigPairOptions>* set) {
  using O = RigPairOptions;
  set->Add("pan-neighbours", &O::pan_neighbours,
           "Pan neighbours matched on each side at the same tilt (1: only "
           "the next pan)")
      .AtLeast(0);
  set->Add("cross-tilt-pan-neighbours", &O::cross_tilt_pan_neighbours,
           "Pan neighbours matched on each side at the adjacent tilts (0: "
           "only the view at the same pan)")
      .AtLeast(0);
  set->Add("tilt-neighbours", &O::tilt_neighbours,
           "Tilt rows matched above and below")
      .AtLeast(0);
  set->Add("exhaustive", &O::exhaustive,
           "Match every pair instead of the rig's neighbours");
}

bool RigPairOptions::Check(std::string* error) const {
  if (!CheckDeclaredRanges(*this, error)) return false;
  if (!exhaustive && pan_neighbours == 0 && tilt_neighbours == 0) {
    *error =
        "pan-neighbours and tilt-neighbours are both 0, so no pair would be "
        "matched (match more neighbours, or exhaustively)";
    return false;
  }
  return true;
}

std::vector<std::pair<std::string, std::string>> RigNeighbourPairs(
    const RigAcquisition& acquisition, const std::vector<RigView>& views,
    const std::vector<std::string>& names, const RigPairOptions& options) {
  std::string error;
  Require<OptionError>(options.Check(&error), error);
  Require(views.size() == names.size(), "RigNeighbourPairs: ", views.size(),
          " views but ", names.size(), " names");
  const int pan_count = acquisition.pan_count;
  const double sweep = std::abs(acquisition.pan_step_deg) * pan_count;
  const bool wraps = pan_count > 2 && std::abs(sweep - 360.0) < 1e-6;

  std::map<std::pair<int, int>, size_t> by_grid;  // (tilt, pan) -> index
  for (size_t i = 0; i < views.size(); ++i) {
    by_grid[{views[i].tilt_index, views[i].pan_index}] = i;
  }
  std::set<std::pair<size_t, size_t>> pairs;
  auto add = [&](size_t i, int tilt, int pan) {
    if (wraps) pan = ((pan % pan_count) + pan_count) % pan_count;
    auto it = by_grid.find({tilt, pan});
    if (it == by_grid.end() || it->second == i) return;
    const size_t j = it->second;
    const size_t a = std::min(i, j), b = std::max(i, j);
    if (views[a].index == views[b].index) return;
    pairs.insert(views[a].index < views[b].index ? std::make_pair(a, b)
                                                 : std::make_pair(b, a));
  };
  for (size_t i = 0; i < views.size(); ++i) {
    const RigView& v = views[i];
    if (options.exhaustive) {
      for (size_t j = i + 1; j < views.size(); ++j) {
        pairs.insert(v.index < views[j].index ? std::make_pair(i, j)
                                              : std::make_pair(j, i));
      }
      continue;
    }
    for (int d = 1; d <= options.pan_neighbours; ++d) {
      add(i, v.tilt_index, v.pan_index + d);
      add(i, v.tilt_index, v.pan_index - d);
    }
    for (int t = 1; t <= options.tilt_neighbours; ++t) {
      for (int tilt : {v.tilt_index - t, v.tilt_index + t}) {
        for (int d = -options.cross_tilt_pan_neighbours;
             d <= options.cross_tilt_pan_neighbours; ++d) {
          add(i, tilt, v.pan_index + d);
        }
      }
    }
  }
  // Sort by the views' plan order, not by position in `views`.
  std::vector<std::pair<size_t, size_t>> ordered(pairs.begin(), pairs.end());
  std::sort(ordered.begin(), ordered.end(), [&](const auto& x, const auto& y) {
    return std::make_pair(views[x.first].index, views[x.second].index) <
           std::make_pair(views[y.first].index, views[y.second].index);
  });
  std::vector<std::pair<std::string, std::string>> result;
  for (const auto& [a, b] : ordered) result.emplace_back(names[a], names[b]);
  return result;
}

void WritePairList(
    const std::filesystem::path& path,
    const std::vector<std::pair<std::string, std::string>>& pairs) {
  std::string text;
  for (const auto& [a, b] : pairs) {
    Require(a.find_first_of(" \t\n") == std::string::npos &&
                b.find_first_of(" \t\n") == std::string::npos,
            path.string(), ": image names with whitespace (\"", a, "\", \"", b,
            "\") cannot go into a colmap pair list; rename the images");
    text += a + " " + b + "\n";
  }
  WriteFileAtomically(path, text);
}

}  // namespace ento3d
