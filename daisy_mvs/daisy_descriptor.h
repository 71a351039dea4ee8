// DAISY descriptors: (Q*T+1) histograms of H orientations, each normalised
// to unit L2 norm, sampled on a centre point and Q rings of T points.
// Ring points are rounded to whole pixel offsets so that a descriptor at a
// pixel reads layer values at pixels, with no interpolation (the rounding
// moves a point by at most half a pixel, small against sigma >= 2.5).
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include <opencv2/core.hpp>

#include "daisy_mvs/daisy_layers.h"
#include "daisy_mvs/daisy_options.h"

namespace ento3d {

// A sample point of the descriptor grid: a pixel offset and its level.
struct DaisyGridPoint {
  int dx = 0;
  int dy = 0;
  int level = 0;  // 0-based ring index; the centre uses level 0
};

// Centre first, then ring 1 (T points counter-clockwise from +x in image
// coordinates), ring 2, ... The order of histograms in a descriptor.
std::vector<DaisyGridPoint> DaisyGrid(const DaisyOptions& options);

// The float descriptor at image pixel (x, y), whose whole grid must lie in
// layers.region(); writes options.DescriptorSize() values.
void ComputeDaisyDescriptor(const DaisyLayers& layers,
                            const std::vector<DaisyGridPoint>& grid,
                            const DaisyOptions& options, int x, int y,
                            float* descriptor);

// Dense descriptors over a rectangle of an image, quantised to 8 bits per
// value (round(255 * v); every value of a normalised histogram is in [0, 1]).
// Only the computed pixels (the mask's) are stored: a specimen with spread
// legs fills a fraction of its bounding box, and 200 bytes per pixel of the
// box would be gigabytes to allocate and page in at 2736x1824.
struct DenseDaisy {
  cv::Rect roi;  // the pixels covered, image coordinates
  int descriptor_size = 0;
  size_t count = 0;  // pixels with a descriptor
  // count * descriptor_size values, pixel by pixel in row-major order (not
  // value-initialised: every slot is written by ComputeDenseDaisy).
  std::unique_ptr<uint8_t[]> data;
  cv::Mat index;  // CV_32SC1, roi-sized: the pixel's slot in data, or -1

  bool Contains(int x, int y) const {
    return roi.contains(cv::Point(x, y)) &&
           index.at<int32_t>(y - roi.y, x - roi.x) >= 0;
  }
  // The descriptor of a pixel that Contains.
  const uint8_t* At(int x, int y) const {
    return AtLocal(x - roi.x, y - roi.y);
  }
  // The descriptor at roi-relative (lx, ly) inside roi, or null.
  const uint8_t* AtLocal(int lx, int ly) const {
    const int32_t slot = index.at<int32_t>(ly, lx);
    return slot < 0 ? nullptr
                    : data.get() + static_cast<size_t>(slot) * descriptor_size;
  }
  size_t MemoryBytes() const {
    return count * descriptor_size + index.total() * sizeof(int32_t);
  }
};

// Computes the descriptors of every pixel of `roi` where `mask` (CV_8UC1,
// image-sized, or empty for all) is non-zero, tile by tile (memory stays at
// one tile's layers per thread), in parallel over tiles.
DenseDaisy ComputeDenseDaisy(const cv::Mat& gray, const cv::Mat& mask,
                             const cv::Rect& roi, const DaisyOptions& options);

}  // namespace ento3d
