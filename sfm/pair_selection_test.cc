#include "sfm/pair_selection.h"

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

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

// An orbit of `count` images, each seeing 40 of 8 * count landmarks (unit
// random descriptors, a little noise per sighting), 8 further round than
// the image before: neighbours share most, the last images share the
// first ones' landmarks again (the orbit closes).
std::vector<ImageFeatures> OrbitFeatures(int count) {
  cv::RNG rng(7);
  const int landmarks = 8 * count;
  cv::Mat pool(landmarks, 128, CV_32F);
  rng.fill(pool, cv::RNG::NORMAL, 0, 1);
  for (int j = 0; j < landmarks; ++j) cv::normalize(pool.row(j), pool.row(j));
  std::vector<ImageFeatures> images(count);
  for (int i = 0; i < count; ++i) {
    cv::Mat d(40, 128, CV_32F);
    for (int r = 0; r < 40; ++r) {
      cv::Mat noise(1, 128, CV_32F);
      rng.fill(noise, cv::RNG::NORMAL, 0, 0.02);
      cv::Mat row = pool.row((8 * i + r) % landmarks) + noise;
      cv::normalize(row, d.row(r));
      images[i].keypoints.emplace_back(r, i, 4.0f, -1.0f, 40.0f - r);
    }
    images[i].descriptors = d;
  }
  return images;
}

bool HasPair(const std::vector<std::pair<int, int>>& pairs, int a, int b) {
  return std::find(pairs.begin(), pairs.end(), std::make_pair(a, b)) !=
         pairs.end();
}

// The window matches each image with the next ones only; the partners the
// preselection finds close the loop between the orbit's end and its start.
TEST(PairSelectionTest, PartnersCloseTheLoopTheWindowMisses) {
  const std::vector<ImageFeatures> orbit = OrbitFeatures(24);
  PairSelectionOptions options;  // the defaults: window 10 (+16), 6 partners
  const std::vector<std::pair<int, int>> pairs = SelectPairs(orbit, options);
  EXPECT_TRUE(HasPair(pairs, 0, 1));
  EXPECT_TRUE(HasPair(pairs, 0, 10));
  EXPECT_FALSE(HasPair(pairs, 0, 12));  // no landmark in common
  // Image 23 sees landmarks 184..191 and 0..31, image 0 sees 0..39.
  EXPECT_TRUE(HasPair(pairs, 0, 23));
  EXPECT_TRUE(HasPair(pairs, 1, 23));
  options.preselect_partners = 0;
  options.quadratic_overlap = false;
  const std::vector<std::pair<int, int>> windowed = SelectPairs(orbit, options);
  EXPECT_FALSE(HasPair(windowed, 0, 23));
  EXPECT_EQ(windowed.size(), 24u * 10 - 55);  // 10 each, fewer at the end
}

// The quadratic overlap adds each image's partners 2^k ahead beyond the
// window (16, 32 for a window of 10 in 40 images), and nothing else.
TEST(PairSelectionTest, QuadraticOverlapAddsPowersOfTwoBeyondTheWindow) {
  const std::vector<ImageFeatures> images = OrbitFeatures(40);
  PairSelectionOptions options;
  options.preselect_partners = 0;
  options.quadratic_overlap = false;
  const size_t windowed = SelectPairs(images, options).size();
  options.quadratic_overlap = true;
  const std::vector<std::pair<int, int>> pairs = SelectPairs(images, options);
  EXPECT_TRUE(HasPair(pairs, 0, 16));
  EXPECT_TRUE(HasPair(pairs, 0, 32));
  EXPECT_TRUE(HasPair(pairs, 23, 39));
  EXPECT_FALSE(HasPair(pairs, 0, 12));
  EXPECT_FALSE(HasPair(pairs, 8, 40 - 1));  // 31 apart
  EXPECT_EQ(pairs.size(), windowed + (40 - 16) + (40 - 32));
}

// Coarse, strong points of each image's own and 30 fine, weak ones that
// images 0 and 7 share: preselecting on the finest features pairs 0 with
// 7, on the strongest it cannot.
TEST(PairSelectionTest, PreselectionMatchesTheFinestFeatures) {
  cv::RNG rng(3);
  cv::Mat shared(30, 128, CV_32F);
  rng.fill(shared, cv::RNG::NORMAL, 0, 1);
  std::vector<ImageFeatures> images(12);
  for (int i = 0; i < 12; ++i) {
    cv::Mat d(330, 128, CV_32F);
    rng.fill(d, cv::RNG::NORMAL, 0, 1);
    for (int r = 0; r < 330; ++r) {
      const bool fine = r >= 300;
      if (fine && (i == 0 || i == 7)) shared.row(r - 300).copyTo(d.row(r));
      cv::normalize(d.row(r), d.row(r));
      images[i].keypoints.emplace_back(static_cast<float>(r),
                                       static_cast<float>(i),
                                       fine ? 2.0f : 16.0f, -1.0f, 400.0f - r);
    }
    images[i].descriptors = d;
  }
  PairSelectionOptions options;
  options.window = 1;
  options.preselect_partners = 1;
  EXPECT_TRUE(HasPair(SelectPairs(images, options), 0, 7));
  options.preselect_finest = false;
  EXPECT_FALSE(HasPair(SelectPairs(images, options), 0, 7));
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
