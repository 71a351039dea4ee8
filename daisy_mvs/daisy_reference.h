// A slow DAISY written straight from the definition, to test the fast one:
// every histogram value is the Gaussian-weighted sum, over a window, of the
// half-rectified directional derivative of the (pre-smoothed, reflected)
// image, computed pixel by pixel with no layers and no separable filters.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "daisy_mvs/daisy_options.h"

namespace ento3d {

std::vector<float> ReferenceDaisyDescriptor(const cv::Mat& gray, int x, int y,
                                            const DaisyOptions& options);

}  // namespace ento3d
