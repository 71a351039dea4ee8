// DAISY descriptors: (Q*T+1) histograms of H orientations, each normalised
// to unit L2 norm, sampled on a centre point and Q rings of T points.
// Ring points are rounded to whole pixel offsets so that a descriptor at a
// pixel reads layer values at pixels, with no interpolation (the rounding
// moves a point by at most half a pixel, small against sigma >= 2.5).
#pragma once

#include <cstdint>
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
struct DenseDaisy {
  cv::Rect roi;  // the pixels covered, image coordinates
  int descriptor_size = 0;
  std::vector<uint8_t> data;  // roi.area() * descriptor_size, row-major
  cv::Mat valid;              // CV_8UC1, roi-sized: 1 where computed

  bool Contains(int x, int y) const {
    return roi.contains(cv::Point(x, y)) &&
           valid.at<uint8_t>(y - roi.y, x - roi.x) != 0;
  }
  const uint8_t* At(int x, int y) const {
    return data.data() +
           (static_cast<size_t>(y - roi.y) * roi.width + (x - roi.x)) *
               descriptor_size;
  }
  size_t MemoryBytes() const { return data.size() + valid.total(); }
};

// Computes the descriptors of every pixel of `roi` where `mask` (CV_8UC1,
// image-sized, or empty for all) is non-zero, tile by tile (memory stays at
// one tile's layers per thread), in parallel over tiles.
DenseDaisy ComputeDenseDaisy(const cv::Mat& gray, const cv::Mat& mask,
                             const cv::Rect& roi, const DaisyOptions& options);

// Squared Euclidean distance between two quantised descriptors, in units of
// (1/255)^2.
inline int DaisyDistanceSquared(const uint8_t* a, const uint8_t* b, int size) {
  int sum = 0;
  for (int i = 0; i < size; ++i) {
    const int d = static_cast<int>(a[i]) - static_cast<int>(b[i]);
    sum += d * d;
  }
  return sum;
}

// The same over the histograms whose bit is set in `histograms` (bit h =
// histogram h of `orientations` values), scaled by all / used so that it
// compares with full distances (for the ratio test and score sigma).
inline int MaskedDaisyDistanceSquared(const uint8_t* a, const uint8_t* b,
                                      int num_histograms, int orientations,
                                      uint64_t histograms, int used) {
  int sum = 0;
  for (int h = 0; h < num_histograms; ++h) {
    if (((histograms >> h) & 1) == 0) continue;
    const int begin = h * orientations;
    for (int i = begin; i < begin + orientations; ++i) {
      const int d = static_cast<int>(a[i]) - static_cast<int>(b[i]);
      sum += d * d;
    }
  }
  return sum * num_histograms / used;
}

}  // namespace ento3d
