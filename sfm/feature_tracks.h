// Feature tracks: chains of pairwise matches joined (union-find) into one
// track per scene point. A track that would hold two points of one image is
// cut to the first of them.
#pragma once

#include <utility>
#include <vector>

namespace ento3d {

struct TrackObservation {
  int view = 0;
  int point = 0;
};

struct FeatureTracks {
  std::vector<std::vector<TrackObservation>> tracks;  // length >= 2
  // track_of[view][point]: index into `tracks`, or -1.
  std::vector<std::vector<int>> track_of;
};

struct TrackMatches {
  int a = 0, b = 0;
  const std::vector<std::pair<int, int>>* matches = nullptr;
};

// `points_per_view[v]` is the number of points of view v.
FeatureTracks BuildFeatureTracks(const std::vector<int>& points_per_view,
                                 const std::vector<TrackMatches>& pairs);

}  // namespace ento3d
