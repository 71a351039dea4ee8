#include "sfm/feature_tracks.h"

#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "core/error.h"

namespace ento3d {
namespace {

using Matches = std::vector<std::pair<int, int>>;

TEST(FeatureTracksTest, ChainsMatchesIntoTracks) {
  const Matches m01 = {{0, 1}, {1, 0}}, m12 = {{1, 2}};
  const FeatureTracks tracks =
      BuildFeatureTracks({2, 3, 3}, {{0, 1, &m01}, {1, 2, &m12}});
  ASSERT_EQ(tracks.tracks.size(), 2u);
  // View 0 point 0 -> view 1 point 1 -> view 2 point 2.
  const int t = tracks.track_of[0][0];
  ASSERT_GE(t, 0);
  EXPECT_EQ(tracks.tracks[t].size(), 3u);
  EXPECT_EQ(tracks.track_of[1][1], t);
  EXPECT_EQ(tracks.track_of[2][2], t);
  EXPECT_EQ(tracks.track_of[1][0], tracks.track_of[0][1]);
  EXPECT_EQ(tracks.track_of[2][0], -1);
  EXPECT_EQ(tracks.refused_matches, 0);
}

TEST(FeatureTracksTest, AWrongFarMatchDoesNotJoinTwoScenePoints) {
  // Consecutive pairs chain point 0 of views 0, 1, 2; the far pair (0, 2)
  // wrongly matches view 0's point 0 with view 2's point 1. Joined, the
  // track would hold two points of view 2; the far match is refused.
  const Matches m01 = {{0, 0}}, m12 = {{0, 0}}, m02 = {{0, 1}};
  const Matches m23 = {{1, 0}};  // the wrong point's own track goes on
  const FeatureTracks tracks = BuildFeatureTracks(
      {1, 1, 2, 1}, {{0, 2, &m02}, {0, 1, &m01}, {1, 2, &m12}, {2, 3, &m23}});
  EXPECT_EQ(tracks.refused_matches, 1);
  ASSERT_EQ(tracks.tracks.size(), 2u);
  const int first = tracks.track_of[0][0];
  EXPECT_EQ(tracks.tracks[first].size(), 3u);
  EXPECT_EQ(tracks.track_of[2][0], first);
  const int second = tracks.track_of[2][1];
  EXPECT_NE(second, first);
  EXPECT_EQ(tracks.track_of[3][0], second);
}

TEST(FeatureTracksTest, RejectsMatchesOutsideTheViews) {
  const Matches bad = {{0, 5}};
  EXPECT_THROW(BuildFeatureTracks({2, 2}, {{0, 1, &bad}}), Error);
  const Matches fine = {{0, 0}};
  EXPECT_THROW(BuildFeatureTracks({2, 2}, {{0, 2, &fine}}), Error);
}

}  // namespace
}  // namespace ento3d
