#include "sfm/pair_selection.h"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "core/error.h"

namespace ento3d {
namespace {

// World-to-camera rotation of view i on a ring, `step_deg` apart.
Eigen::Matrix3d RingRotation(int i, double step_deg) {
  return Eigen::AngleAxisd(i * step_deg * M_PI / 180, Eigen::Vector3d::UnitY())
      .toRotationMatrix();
}

PairGeometry TruePair(int a, int b, int inliers, double step_deg,
                      double noise_deg = 0) {
  PairGeometry p;
  p.a = a;
  p.b = b;
  p.inliers = inliers;
  p.b_from_a = Eigen::AngleAxisd(noise_deg * M_PI / 180,
                                 Eigen::Vector3d(1, 1, 0).normalized()) *
               RingRotation(b, step_deg) *
               RingRotation(a, step_deg).transpose();
  return p;
}

// A ring whose views are matched to their next two, plus the failure modes
// the loop check is for: a strongly "verified" pair across the ring from
// repeated texture (its rotation is that of the mirror view), and a weak
// chance pair that lies in no triangle.
TEST(PairSelectionTest, LoopCheckDropsPairsNoLoopConfirms) {
  const double step = 7.7;
  std::vector<PairGeometry> pairs;
  for (int a = 0; a < 12; ++a)
    for (int b = a + 1; b <= std::min(11, a + 2); ++b)
      pairs.push_back(TruePair(a, b, 300, step, a % 3 == 0 ? 3.0 : 0.0));
  // Repeated texture: views 2 and 9, and 2 and 8, matched with many
  // inliers but with rotations unrelated to the true ones; with the right
  // pair (8, 9) they form a triangle that does not close.
  PairGeometry wrong = TruePair(2, 9, 250, step);
  wrong.b_from_a =
      Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  pairs.push_back(wrong);
  PairGeometry wrong2 = TruePair(2, 8, 120, step);
  wrong2.b_from_a =
      Eigen::AngleAxisd(0.9, Eigen::Vector3d::UnitX()).toRotationMatrix();
  pairs.push_back(wrong2);
  // A weak chance pair and a strong one in no triangle (a closure).
  pairs.push_back(TruePair(0, 6, 20, step));
  pairs.push_back(TruePair(11, 20, 200, step));
  const std::vector<bool> keep = ConsistentPairs(pairs, {});
  ASSERT_EQ(keep.size(), pairs.size());
  const size_t ring = pairs.size() - 4;
  for (size_t k = 0; k < ring; ++k)
    EXPECT_TRUE(keep[k]) << pairs[k].a << "-" << pairs[k].b;
  EXPECT_FALSE(keep[ring]) << "2-9 across the ring";
  EXPECT_FALSE(keep[ring + 1]) << "2-8 across the ring";
  EXPECT_FALSE(keep[ring + 2]) << "weak unchecked 0-6";
  EXPECT_TRUE(keep[ring + 3]) << "strong unchecked 11-20";
}

TEST(PairSelectionTest, LoopCheckRejectsBadInput) {
  PairConsistencyOptions options;
  options.max_loop_deg = 0;
  EXPECT_THROW(ConsistentPairs({}, options), OptionError);
  PairGeometry self;
  self.a = self.b = 3;
  EXPECT_THROW(ConsistentPairs({self}, {}), Error);
  EXPECT_TRUE(ConsistentPairs({}, {}).empty());
}

}  // namespace
}  // namespace ento3d
