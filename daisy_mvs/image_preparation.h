// What is done to a view's image before its DAISY descriptors: shading
// removal and background filling, both optional (DaisyMvsOptions); and
// which of its pixels have texture enough to be matched at all.
#pragma once

#include <opencv2/core.hpp>

namespace ento3d {

// The image divided by its local mean (Gaussian of `sigma`), scaled to
// 8 bits around 128: texture without the smooth, view-dependent shading.
// `gray` itself when sigma <= 0.
cv::Mat RemoveShading(const cv::Mat& gray, double sigma);

// The image (CV_8UC1) with every background pixel (0 in `mask`) replaced
// by its nearest specimen pixel, so that the silhouette leaves no gradient:
// a silhouette moves with a thin part's axis, not with its surface, and
// matched as an edge it puts a leg's depth behind its surface. `gray`
// itself when the mask is empty or has no specimen pixel.
cv::Mat FillBackground(const cv::Mat& gray, const cv::Mat& mask);

// `mask` (CV_8UC1) without the pixels of `gray` whose standard deviation
// over the (2 radius + 1)^2 window around them is below `min_std` grey
// levels. `mask` itself when min_std <= 0.
cv::Mat TexturedPixels(const cv::Mat& gray, int radius, double min_std,
                       const cv::Mat& mask);

}  // namespace ento3d
