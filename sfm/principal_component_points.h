// The UAV paper's feature compression (docs/methods.md §3): each
// image's feature points are reduced to three principal component points
// (PCPs) - their centroid and the centroid moved one standard deviation
// along each principal axis of the points' spread - so that how far two
// images moved apart is estimated from three small groups of descriptors
// instead of matching all of them. Used to select key images.
#pragma once

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/option_set.h"
#include "sfm/feature_detection.h"
#include "sfm/feature_matching.h"
#include "sfm/key_images.h"

namespace ento3d {

// Centroid, centroid + sqrt(l1) v1, centroid + sqrt(l2) v2 of the keypoint
// positions (l1 >= l2 the covariance's eigenvalues, v1, v2 its unit
// eigenvectors). All three are the centroid for fewer than 3 points.
std::array<Eigen::Vector2d, 3> ComputePrincipalComponentPoints(
    const std::vector<cv::KeyPoint>& keypoints);

struct PcpFlowOptions {
  // Each PCP is represented by this many of the image's keypoints nearest
  // to it (a PCP is a location, not a feature, so it is matched through
  // its neighbours' descriptors). 3 x this many descriptors are matched
  // instead of all of them.
  int points_per_pcp = 8;
  // Compare: match every keypoint (plain matching) instead of the PCPs'.
  bool all_points = false;
  MatchOptions matching;  // ratio test (the mutual check is not used)
  bool Check(std::string* error) const;
};

// Its fields, declared once (core/option_set.h): the flags of `ento3d
// sfm` and usfm_bench.
void DescribeOptions(OptionSet<PcpFlowOptions>* set);

// Median displacement (pixels) of the matched PCP neighbours from `from`
// to `to`, and the share of them matched.
KeyFlow MeasurePcpFlow(const ImageFeatures& from, const ImageFeatures& to,
                       const PcpFlowOptions& options);

// Key images chosen by PCP flow with the shared rule (WalkKeyImages).
// `features` are every frame's, in sequence order; `diagonal_px` is the
// image diagonal.
KeyImageSelection SelectKeyImagesByPcp(
    const std::vector<ImageFeatures>& features, double diagonal_px,
    const KeyImageOptions& options, const PcpFlowOptions& pcp);

}  // namespace ento3d
