#include "sfm/feature_tracks.h"

#include <algorithm>
#include <cstdlib>
#include <iterator>
#include <numeric>
#include <unordered_map>

#include "core/error.h"

namespace ento3d {
namespace {

int FindRoot(std::vector<int>* parent, int x) {
  while ((*parent)[x] != x) {
    (*parent)[x] = (*parent)[(*parent)[x]];
    x = (*parent)[x];
  }
  return x;
}

}  // namespace

FeatureTracks BuildFeatureTracks(const std::vector<int>& points_per_view,
                                 const std::vector<TrackMatches>& pairs) {
  const int num_views = static_cast<int>(points_per_view.size());
  std::vector<int> offset(num_views + 1, 0);
  for (int v = 0; v < num_views; ++v)
    offset[v + 1] = offset[v] + points_per_view[v];
  std::vector<int> parent(offset[num_views]);
  std::iota(parent.begin(), parent.end(), 0);
  // views_of[root]: the sorted views of the root's set.
  std::vector<std::vector<int>> views_of(offset[num_views]);
  for (int v = 0; v < num_views; ++v)
    for (int x = offset[v]; x < offset[v + 1]; ++x) views_of[x] = {v};
  // Nearest pairs first: in a sequence they are the surest matches.
  std::vector<const TrackMatches*> order;
  for (const TrackMatches& pair : pairs) order.push_back(&pair);
  std::stable_sort(order.begin(), order.end(),
                   [](const auto* x, const auto* y) {
                     return std::abs(x->b - x->a) < std::abs(y->b - y->a);
                   });
  FeatureTracks result;
  for (const TrackMatches* pair : order) {
    Require(pair->a >= 0 && pair->a < num_views && pair->b >= 0 &&
                pair->b < num_views && pair->a != pair->b,
            "matches name views ", pair->a, " and ", pair->b, " of ",
            num_views);
    for (const auto& [i, j] : *pair->matches) {
      Require(i >= 0 && i < points_per_view[pair->a] && j >= 0 &&
                  j < points_per_view[pair->b],
              "match (", i, ", ", j, ") between views ", pair->a, " and ",
              pair->b, " names a point that does not exist");
      const int ra = FindRoot(&parent, offset[pair->a] + i);
      const int rb = FindRoot(&parent, offset[pair->b] + j);
      if (ra == rb) continue;
      const std::vector<int>& va = views_of[ra];
      const std::vector<int>& vb = views_of[rb];
      std::vector<int> joined;
      std::set_union(va.begin(), va.end(), vb.begin(), vb.end(),
                     std::back_inserter(joined));
      if (joined.size() < va.size() + vb.size()) {
        // Two points of one image would share a track: this match, or
        // one joined before it, is wrong; keep the nearer pairs' choice.
        ++result.refused_matches;
        continue;
      }
      parent[ra] = rb;
      views_of[rb] = std::move(joined);
      views_of[ra] = std::vector<int>();  // frees it
    }
  }
  result.track_of.resize(num_views);
  for (int v = 0; v < num_views; ++v)
    result.track_of[v].assign(points_per_view[v], -1);
  std::unordered_map<int, int> track_of_root;
  std::vector<std::vector<TrackObservation>> groups;
  for (int v = 0; v < num_views; ++v) {
    for (int p = 0; p < points_per_view[v]; ++p) {
      const int root = FindRoot(&parent, offset[v] + p);
      auto [it, inserted] =
          track_of_root.emplace(root, static_cast<int>(groups.size()));
      if (inserted) groups.emplace_back();
      groups[it->second].push_back({v, p});
    }
  }
  // The joins refused above leave at most one point per image in a group.
  for (auto& group : groups) {
    if (group.size() < 2) continue;
    const int id = static_cast<int>(result.tracks.size());
    for (const TrackObservation& o : group)
      result.track_of[o.view][o.point] = id;
    result.tracks.push_back(std::move(group));
  }
  return result;
}

}  // namespace ento3d
