// Descriptor matching (nearest neighbour with Lowe's ratio test and a mutual
// check) and geometric verification of the matches of an image pair by an
// essential matrix (known intrinsics) or a fundamental matrix with RANSAC.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "core/option_set.h"

namespace ento3d {

struct MatchOptions {
  // Best distance must be below this fraction of the second best.
  double ratio = 0.8;
  // Keep a match only when each point is the other's nearest neighbour.
  bool mutual = true;
  // Largest descriptor distance (L2) of a match; 0: any. COLMAP's matcher
  // has such a limit (0.7 as an angle, about 0.69 in L2); off, as it changed
  // nothing here (docs/tuning.md: MatchOptions::max_distance).
  double max_distance = 0;
  bool Check(std::string* error) const;
};

// Its fields, declared once (core/option_set.h): the flags of `ento3d
// sfm` and usfm_bench.
void DescribeOptions(OptionSet<MatchOptions>* set);

// Index pairs (into a's rows, into b's rows). Descriptors are CV_32F rows
// of equal width; empty inputs give no matches.
std::vector<std::pair<int, int>> MatchDescriptors(const cv::Mat& a,
                                                  const cv::Mat& b,
                                                  const MatchOptions& options);

// The pairs (i, forward[i]) with forward[i] >= 0, keeping only those whose
// choice is mutual (backward[forward[i]] == i) when `backward` is given:
// the last step of every nearest-neighbour matcher here.
std::vector<std::pair<int, int>> CollectMatches(
    const std::vector<int>& forward, const std::vector<int>* backward);

// One-to-one pairs (index in a, index in b) of points closer than
// `tolerance` pixels, the closest first (greedy): points found again at a
// known position (repeatability), or tracked points snapped to detected
// ones.
std::vector<std::pair<int, int>> MatchNearestPoints(
    const std::vector<cv::Point2d>& a, const std::vector<cv::Point2d>& b,
    double tolerance);

enum class VerificationModel { kEssential, kFundamental };

struct VerifyOptions {
  // Essential matrix on normalised coordinates, or fundamental on pixels.
  VerificationModel model = VerificationModel::kEssential;
  // RANSAC inlier threshold in pixels (epipolar distance).
  double max_error_px = 2.0;
  // RANSAC confidence.
  double confidence = 0.999;
  // Fewest inliers for the pair to count as verified.
  int min_inliers = 15;
  // 0: RANSAC sees the matches in their given order. Otherwise it sees them
  // shuffled by this seed: OpenCV's RANSAC draws its samples from a fixed
  // seed, so only a different order gives different draws, and reruns with
  // several seeds show how much a reconstruction depends on them.
  int ransac_seed = 0;
  bool Check(std::string* error) const;
};

// Its fields, declared once (core/option_set.h): the flags of `ento3d
// sfm` and usfm_bench.
void DescribeOptions(OptionSet<VerifyOptions>* set);

struct VerifiedPair {
  std::vector<std::pair<int, int>> inliers;         // subset of the matches
  Eigen::Matrix3d model = Eigen::Matrix3d::Zero();  // E or F
  bool verified = false;  // at least min_inliers inliers
};

// `points_a` / `points_b` are the matched points: normalised camera
// coordinates for kEssential (then `focal_px` converts the threshold),
// pixels for kFundamental.
VerifiedPair VerifyMatches(const std::vector<Eigen::Vector2d>& points_a,
                           const std::vector<Eigen::Vector2d>& points_b,
                           const std::vector<std::pair<int, int>>& matches,
                           double focal_px, const VerifyOptions& options);

}  // namespace ento3d
