#include "daisy_mvs/daisy_descriptor.h"

#include <cmath>

#include "core/error.h"

namespace ento3d {

std::vector<DaisyGridPoint> DaisyGrid(const DaisyOptions& options) {
  std::vector<DaisyGridPoint> grid;
  grid.push_back({0, 0, 0});
  for (int ring = 1; ring <= options.rings; ++ring) {
    const double r = options.RingRadius(ring);
    for (int t = 0; t < options.ring_samples; ++t) {
      const double angle = 2.0 * M_PI * t / options.ring_samples;
      grid.push_back({static_cast<int>(std::lround(r * std::cos(angle))),
                      static_cast<int>(std::lround(r * std::sin(angle))),
                      ring - 1});
    }
  }
  return grid;
}

void ComputeDaisyDescriptor(const DaisyLayers& layers,
                            const std::vector<DaisyGridPoint>& grid,
                            const DaisyOptions& options, int x, int y,
                            float* descriptor) {
  const int h = options.orientations;
  for (size_t k = 0; k < grid.size(); ++k) {
    const float* hist =
        layers.Histogram(grid[k].level, x + grid[k].dx, y + grid[k].dy);
    float* out = descriptor + k * h;
    float norm2 = 0.0f;
    for (int o = 0; o < h; ++o) norm2 += hist[o] * hist[o];
    const float norm = std::sqrt(norm2);
    const float scale = norm >= options.min_histogram_norm ? 1.0f / norm : 0.0f;
    for (int o = 0; o < h; ++o) out[o] = hist[o] * scale;
  }
}

DenseDaisy ComputeDenseDaisy(const cv::Mat& gray, const cv::Mat& mask,
                             const cv::Rect& roi, const DaisyOptions& options) {
  std::string error;
  if (!options.Check(&error)) throw OptionError(error);
  Require(
      mask.empty() || (mask.type() == CV_8UC1 && mask.size() == gray.size()),
      "ComputeDenseDaisy: the mask must be CV_8UC1 and the size of the image");
  DenseDaisy dense;
  dense.roi = roi & cv::Rect(0, 0, gray.cols, gray.rows);
  dense.descriptor_size = options.DescriptorSize();
  dense.index = cv::Mat(dense.roi.size(), CV_32SC1, cv::Scalar(-1));
  for (int y = 0; y < dense.roi.height; ++y) {
    const uint8_t* mask_row =
        mask.empty() ? nullptr : mask.ptr<uint8_t>(y + dense.roi.y);
    int32_t* slot = dense.index.ptr<int32_t>(y);
    for (int x = 0; x < dense.roi.width; ++x) {
      if (mask_row == nullptr || mask_row[x + dense.roi.x] != 0)
        slot[x] = static_cast<int32_t>(dense.count++);
    }
  }
  Require(dense.count < static_cast<size_t>(INT32_MAX),
          "ComputeDenseDaisy: too many pixels (", dense.count, ")");
  dense.data.reset(new uint8_t[dense.count * dense.descriptor_size]);
  if (dense.roi.empty()) return dense;

  const std::vector<DaisyGridPoint> grid = DaisyGrid(options);
  const int tile = options.tile_size;
  const int tiles_x = (dense.roi.width + tile - 1) / tile;
  const int tiles_y = (dense.roi.height + tile - 1) / tile;
  const int num_tiles = tiles_x * tiles_y;

#pragma omp parallel for schedule(dynamic)
  for (int t = 0; t < num_tiles; ++t) {
    const cv::Rect cell(dense.roi.x + (t % tiles_x) * tile,
                        dense.roi.y + (t / tiles_x) * tile, tile, tile);
    const cv::Rect target = cell & dense.roi;
    // Skip tiles without a single masked pixel: no layers to compute.
    if (!mask.empty() && cv::countNonZero(mask(target)) == 0) continue;
    const cv::Rect layer_region(
        target.x - options.radius, target.y - options.radius,
        target.width + 2 * options.radius, target.height + 2 * options.radius);
    const DaisyLayers layers(gray, layer_region, options);
    std::vector<float> descriptor(dense.descriptor_size);
    for (int y = target.y; y < target.br().y; ++y) {
      const uint8_t* mask_row = mask.empty() ? nullptr : mask.ptr<uint8_t>(y);
      for (int x = target.x; x < target.br().x; ++x) {
        if (mask_row != nullptr && mask_row[x] == 0) continue;
        ComputeDaisyDescriptor(layers, grid, options, x, y, descriptor.data());
        uint8_t* out =
            dense.data.get() + static_cast<size_t>(dense.index.at<int32_t>(
                                   y - dense.roi.y, x - dense.roi.x)) *
                                   dense.descriptor_size;
        // Values are in [0, 1]: adding 0.5 and truncating rounds them as
        // lround does (but for float rounding a hair below a half), and
        // several times faster.
        for (int i = 0; i < dense.descriptor_size; ++i)
          out[i] = static_cast<uint8_t>(255.0f * descriptor[i] + 0.5f);
      }
    }
  }
  return dense;
}

}  // namespace ento3d
