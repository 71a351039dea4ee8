// Feature tracks: chains of pairwise matches joined (union-find) into one
// track per scene point. Matches of nearer pairs (|b - a|) join first, and a
// match that would put two points of one image into a track is refused, so
// that one wrong match does not chain two scene points into one track.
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
  long refused_matches = 0;  // that would have joined two points of an image
};

struct TrackMatches {
  int a = 0, b = 0;
  const std::vector<std::pair<int, int>>* matches = nullptr;
};

// `points_per_view[v]` is the number of points of view v.
FeatureTracks BuildFeatureTracks(const std::vector<int>& points_per_view,
                                 const std::vector<TrackMatches>& pairs);

}  // namespace ento3d
