// Multi-view consistency (the paper's C test, generalised): each pixel has
// one depth per neighbour pair; the depth that the most pairs agree with is
// kept when enough pairs agree, as the mean of the agreeing depths.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "daisy_mvs/epipolar_matcher.h"
#include "daisy_mvs/mvs_options.h"

namespace ento3d {

struct ViewDepth {
  int stride = 1;
  cv::Mat depth;       // CV_32F, strided; 0 = no depth
  cv::Mat confidence;  // CV_32F in [0, 1]: agreeing pairs / pairs
  cv::Mat normal;      // CV_32FC3 unit normals in camera coordinates, or 0
};

// `focal_px` converts the ground-pixel tolerance into depth.
ViewDepth CombinePairDepths(const std::vector<PairDepth>& pairs,
                            double focal_px, const DaisyMvsOptions& options);

// Normals from the depth map (cross product of neighbouring back-projected
// points, facing the camera).
void ComputeDepthNormals(const Camera& camera, ViewDepth* view_depth);

}  // namespace ento3d
