#include "colmap_bridge/rig_pairs.h"

#include <algorithm>
#include <set>

#include <gtest/gtest.h>

#include "colmap_bridge/test_support.h"
#include "core/error.h"

namespace ento3d {
namespace {

struct Plan {
  RigModel rig;
  std::vector<RigView> views;
  std::vector<std::string> names;
};

Plan MakePlan(int pans, double pan_step, std::vector<double> tilts) {
  RigConfig config;
  config.acquisition.pan_count = pans;
  config.acquisition.pan_step_deg = pan_step;
  config.acquisition.tilts_deg = std::move(tilts);
  Plan plan{RigModel(config), {}, {}};
  plan.views = plan.rig.views();
  for (const RigView& v : plan.views) plan.names.push_back(v.name + ".png");
  return plan;
}

bool HasPair(const std::vector<std::pair<std::string, std::string>>& pairs,
             const std::string& a, const std::string& b) {
  return std::count(pairs.begin(), pairs.end(), std::make_pair(a, b)) +
             std::count(pairs.begin(), pairs.end(), std::make_pair(b, a)) ==
         1;
}

TEST(RigPairs, NeighboursInPanAndTiltWrapAroundTheCircle) {
  const Plan plan = MakePlan(20, 18.0, {-45, 0, 45});
  const auto pairs = RigNeighbourPairs(
      plan.rig.config().acquisition, plan.views, plan.names, RigPairOptions{});
  // Per view: 2 pans on each side (4) and 3 views in each adjacent tilt row.
  // Same-tilt pairs: 3 rows x 20 x 2; cross-tilt: 2 row pairs x 20 x 3.
  EXPECT_EQ(pairs.size(), 3u * 20 * 2 + 2u * 20 * 3);
  EXPECT_TRUE(HasPair(pairs, "t0_p00.png", "t0_p01.png"));
  EXPECT_TRUE(HasPair(pairs, "t0_p00.png", "t0_p02.png"));
  EXPECT_TRUE(HasPair(pairs, "t0_p00.png", "t0_p19.png"));  // wraps
  EXPECT_TRUE(HasPair(pairs, "t0_p00.png", "t0_p18.png"));
  EXPECT_FALSE(HasPair(pairs, "t0_p00.png", "t0_p03.png"));
  EXPECT_TRUE(HasPair(pairs, "t0_p05.png", "t1_p04.png"));
  EXPECT_TRUE(HasPair(pairs, "t1_p05.png", "t0_p05.png"));
  EXPECT_FALSE(HasPair(pairs, "t0_p05.png", "t2_p05.png"));  // two rows away
  // Each pair once, never a view with itself.
  std::set<std::pair<std::string, std::string>> unique;
  for (const auto& [a, b] : pairs) {
    EXPECT_NE(a, b);
    std::pair<std::string, std::string> key = std::minmax(a, b);
    EXPECT_TRUE(unique.insert(key).second) << a << " " << b;
  }
}

TEST(RigPairs, PartialSweepDoesNotWrapAndMissingViewsAreSkipped) {
  Plan plan = MakePlan(10, 18.0, {0});  // 180 degrees: no wrap
  const RigAcquisition& acquisition = plan.rig.config().acquisition;
  auto pairs =
      RigNeighbourPairs(acquisition, plan.views, plan.names, RigPairOptions{});
  EXPECT_FALSE(HasPair(pairs, "t0_p00.png", "t0_p09.png"));
  EXPECT_EQ(pairs.size(), 9u + 8u);
  // Drop view 1: its pairs go, the others stay.
  plan.views.erase(plan.views.begin() + 1);
  plan.names.erase(plan.names.begin() + 1);
  pairs =
      RigNeighbourPairs(acquisition, plan.views, plan.names, RigPairOptions{});
  EXPECT_TRUE(HasPair(pairs, "t0_p00.png", "t0_p02.png"));
  for (const auto& [a, b] : pairs) {
    EXPECT_NE(a, "t0_p01.png");
    EXPECT_NE(b, "t0_p01.png");
  }
}

TEST(RigPairs, ExhaustiveListsEveryPairAndBadOptionsAreRefused) {
  const Plan plan = MakePlan(6, 60.0, {0, 30});
  RigPairOptions options;
  options.exhaustive = true;
  const auto pairs = RigNeighbourPairs(plan.rig.config().acquisition,
                                       plan.views, plan.names, options);
  EXPECT_EQ(pairs.size(), 12u * 11 / 2);
  RigPairOptions bad;
  bad.pan_neighbours = -1;
  std::string error;
  EXPECT_FALSE(bad.Check(&error));
  EXPECT_NE(error.find("pan-neighbours"), std::string::npos);
  EXPECT_THROW(RigNeighbourPairs(plan.rig.config().acquisition, plan.views,
                                 plan.names, bad),
               OptionError);
}

TEST(RigPairs, PairListIsWhatMatchesImporterReads) {
  const std::filesystem::path dir = testing::FreshTempDir("rig_pairs_list");
  WritePairList(dir / "pairs.txt", {{"a.png", "b.png"}, {"a.png", "c.png"}});
  EXPECT_EQ(testing::FileBytes(dir / "pairs.txt"),
            "a.png b.png\na.png c.png\n");
  EXPECT_THROW(WritePairList(dir / "bad.txt", {{"a b.png", "c.png"}}), Error);
  EXPECT_FALSE(std::filesystem::exists(dir / "bad.txt"));
}

}  // namespace
}  // namespace ento3d
