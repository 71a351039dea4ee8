// Step 1-5 of the reference method for one (reference, neighbour) pair: for
// every reference pixel, walk the epipolar line in the neighbour at about one
// pixel per depth sample, compare DAISY descriptors, keep the best depth if
// it is unambiguous (best/second-best score ratio), refine it to sub-sample
// precision.
#pragma once

#include <opencv2/core.hpp>

#include "daisy_mvs/daisy_descriptor.h"
#include "daisy_mvs/mvs_options.h"
#include "daisy_mvs/mvs_view.h"

namespace ento3d {

// Maps at the reference's strided resolution: map pixel (c, r) is image
// pixel (c * stride, r * stride), whose centre is at (+0.5, +0.5).
struct PairDepth {
  cv::Mat depth;  // CV_32F, depth along the reference's optical axis; 0 = none
  cv::Mat ratio;  // CV_32F, best / second-best score where depth > 0
};

struct PairMatchStats {
  long pixels = 0;           // reference pixels tried
  long pixels_in_range = 0;  // of which the depth range was not empty
  long accepted = 0;         // with an unambiguous best depth
  long samples = 0;          // descriptor comparisons
};

// `ref_mask` (CV_8UC1, the reference image's size, dilated) selects the
// pixels to match; `ref_desc` must hold their descriptors and `nbr_desc`
// those of the neighbour's dilated mask.
PairDepth MatchPair(const MvsView& ref, const DenseDaisy& ref_desc,
                    const cv::Mat& ref_mask, const MvsView& neighbour,
                    const DenseDaisy& nbr_desc, const BoundingSphere& sphere,
                    const DaisyMvsOptions& options, PairMatchStats* stats);

// The depth range [near, far] of a ray from `centre` along `direction`
// (whose camera-z component is 1, so the parameter is depth) through the
// sphere; false when it misses or lies behind.
bool RayDepthRange(const Eigen::Vector3d& centre,
                   const Eigen::Vector3d& direction,
                   const BoundingSphere& sphere, double* near_depth,
                   double* far_depth);

// Vertex of the parabola through three equally spaced values, in units of
// their spacing from the middle one, within [-0.5, 0.5]; 0 when flat.
double ParabolaOffset(double before, double middle, double after);

}  // namespace ento3d
