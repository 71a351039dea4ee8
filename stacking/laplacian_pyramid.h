// Gaussian and Laplacian pyramids (Burt and Adelson 1983) of float images,
// the multi-scale domain in which focus slices are blended without seams.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

namespace ento3d {

// Level 0 is full resolution; each next level halves the size (rounding up).
using Pyramid = std::vector<cv::Mat>;

// Number of levels (>= 1) for an image of `size`: halve until the short side
// would drop below `min_size` pixels, at most `max_levels`.
int PyramidLevelsFor(cv::Size size, int max_levels, int min_size = 16);

// `image`: CV_32F with any channel count.
Pyramid BuildGaussianPyramid(const cv::Mat& image, int levels);
// Band-pass levels 0..levels-2 and the low-pass residual as the last level.
Pyramid BuildLaplacianPyramid(const cv::Mat& image, int levels);
// The same into `pyramid`, reusing its buffers when the sizes match (large
// fresh allocations cost page faults on every slice).
void BuildGaussianPyramidInto(const cv::Mat& image, int levels,
                              Pyramid* pyramid);
// `scratch` holds one buffer per level: one buffer shared by levels of
// different sizes would be reallocated at every level.
void BuildLaplacianPyramidInto(const cv::Mat& image, int levels,
                               Pyramid* pyramid, Pyramid* scratch);
// Inverse of BuildLaplacianPyramid.
cv::Mat CollapseLaplacianPyramid(const Pyramid& pyramid);

}  // namespace ento3d
