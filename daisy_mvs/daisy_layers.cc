#include "daisy_mvs/daisy_layers.h"

#include <cmath>

#include <opencv2/imgproc.hpp>

#include "core/error.h"

namespace ento3d {

cv::Mat ExtractReflected(const cv::Mat& gray, const cv::Rect& rect) {
  Require(
      gray.channels() == 1 && (gray.depth() == CV_8U || gray.depth() == CV_32F),
      "DAISY needs a single-channel 8-bit or float image");
  cv::Mat source;
  gray.convertTo(source, CV_32F);
  std::vector<int> cols(rect.width);
  for (int c = 0; c < rect.width; ++c) {
    cols[c] =
        cv::borderInterpolate(rect.x + c, source.cols, cv::BORDER_REFLECT_101);
  }
  cv::Mat out(rect.height, rect.width, CV_32F);
  for (int r = 0; r < rect.height; ++r) {
    const float* src = source.ptr<float>(
        cv::borderInterpolate(rect.y + r, source.rows, cv::BORDER_REFLECT_101));
    float* dst = out.ptr<float>(r);
    for (int c = 0; c < rect.width; ++c) dst[c] = src[cols[c]];
  }
  return out;
}

namespace {

cv::Mat Blur(const cv::Mat& in, double sigma, const DaisyOptions& options) {
  if (sigma <= 0) return in;
  const int k = options.KernelRadius(sigma);
  cv::Mat out;
  // Borders here are garbage that the caller crops away.
  cv::GaussianBlur(in, out, cv::Size(2 * k + 1, 2 * k + 1), sigma, sigma,
                   cv::BORDER_REPLICATE);
  return out;
}

}  // namespace

DaisyLayers::DaisyLayers(const cv::Mat& gray, const cv::Rect& region,
                         const DaisyOptions& options)
    : region_(region), orientations_(options.orientations) {
  std::string error;
  if (!options.Check(&error)) throw OptionError(error);
  const int pre = options.KernelRadius(options.pre_smoothing_sigma);
  const int max_level = options.KernelRadius(options.RingSigma(options.rings));
  const int margin = pre + 1 + max_level;
  const cv::Rect padded(region.x - margin, region.y - margin,
                        region.width + 2 * margin, region.height + 2 * margin);
  const cv::Mat smoothed = Blur(ExtractReflected(gray, padded),
                                options.pre_smoothing_sigma, options);

  // Central differences; rows/cols at the padded border stay zero and are
  // cropped away below.
  const int h = options.orientations;
  std::vector<cv::Mat> oriented(h);
  for (cv::Mat& m : oriented) m = cv::Mat::zeros(padded.size(), CV_32F);
  std::vector<float> cos_o(h), sin_o(h);
  for (int o = 0; o < h; ++o) {
    cos_o[o] = static_cast<float>(std::cos(2.0 * M_PI * o / h));
    sin_o[o] = static_cast<float>(std::sin(2.0 * M_PI * o / h));
  }
  for (int r = 1; r + 1 < padded.height; ++r) {
    const float* up = smoothed.ptr<float>(r - 1);
    const float* row = smoothed.ptr<float>(r);
    const float* down = smoothed.ptr<float>(r + 1);
    for (int c = 1; c + 1 < padded.width; ++c) {
      const float gx = 0.5f * (row[c + 1] - row[c - 1]);
      const float gy = 0.5f * (down[c] - up[c]);
      for (int o = 0; o < h; ++o) {
        oriented[o].ptr<float>(r)[c] =
            std::max(0.0f, cos_o[o] * gx + sin_o[o] * gy);
      }
    }
  }

  const cv::Rect inner(margin, margin, region.width, region.height);
  levels_.resize(options.rings);
  std::vector<cv::Mat> channels(h);
  for (int level = 0; level < options.rings; ++level) {
    const double sigma = options.RingSigma(level + 1);
    for (int o = 0; o < h; ++o)
      channels[o] = Blur(oriented[o], sigma, options)(inner);
    cv::merge(channels, levels_[level]);
  }
}

}  // namespace ento3d
