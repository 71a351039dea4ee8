#include "daisy_mvs/daisy_reference.h"

#include <cmath>

#include "daisy_mvs/daisy_descriptor.h"

namespace ento3d {
namespace {

// Normalised 1D Gaussian weights over [-radius, radius].
std::vector<double> Weights(double sigma, int radius) {
  std::vector<double> w(2 * radius + 1);
  double sum = 0;
  for (int i = -radius; i <= radius; ++i) {
    w[i + radius] = sigma > 0 ? std::exp(-0.5 * i * i / (sigma * sigma))
                              : (i == 0 ? 1.0 : 0.0);
    sum += w[i + radius];
  }
  for (double& v : w) v /= sum;
  return w;
}

class ReferenceImage {
 public:
  ReferenceImage(const cv::Mat& gray, const DaisyOptions& options)
      : options_(options) {
    gray.convertTo(image_, CV_64F);
    pre_radius_ = options.KernelRadius(options.pre_smoothing_sigma);
    pre_weights_ = Weights(options.pre_smoothing_sigma, pre_radius_);
  }

  // The reflected image at any integer position.
  double Pixel(int x, int y) const {
    return image_.at<double>(
        cv::borderInterpolate(y, image_.rows, cv::BORDER_REFLECT_101),
        cv::borderInterpolate(x, image_.cols, cv::BORDER_REFLECT_101));
  }

  double Smoothed(int x, int y) const {
    double sum = 0;
    for (int j = -pre_radius_; j <= pre_radius_; ++j) {
      for (int i = -pre_radius_; i <= pre_radius_; ++i) {
        sum += pre_weights_[i + pre_radius_] * pre_weights_[j + pre_radius_] *
               Pixel(x + i, y + j);
      }
    }
    return sum;
  }

  // max(0, d/do I) for orientation o at a pixel.
  double Oriented(int x, int y, int o) const {
    const double gx = 0.5 * (Smoothed(x + 1, y) - Smoothed(x - 1, y));
    const double gy = 0.5 * (Smoothed(x, y + 1) - Smoothed(x, y - 1));
    const double angle = 2.0 * M_PI * o / options_.orientations;
    return std::max(0.0, std::cos(angle) * gx + std::sin(angle) * gy);
  }

  // The Gaussian-weighted histogram around (x, y).
  std::vector<double> Histogram(int x, int y, double sigma) const {
    const int radius = options_.KernelRadius(sigma);
    const std::vector<double> w = Weights(sigma, radius);
    std::vector<double> hist(options_.orientations, 0.0);
    for (int j = -radius; j <= radius; ++j) {
      for (int i = -radius; i <= radius; ++i) {
        const double weight = w[i + radius] * w[j + radius];
        for (int o = 0; o < options_.orientations; ++o) {
          hist[o] += weight * Oriented(x + i, y + j, o);
        }
      }
    }
    return hist;
  }

 private:
  const DaisyOptions& options_;
  cv::Mat image_;
  int pre_radius_ = 0;
  std::vector<double> pre_weights_;
};

}  // namespace

std::vector<float> ReferenceDaisyDescriptor(const cv::Mat& gray, int x, int y,
                                            const DaisyOptions& options) {
  const ReferenceImage image(gray, options);
  std::vector<float> descriptor;
  for (const DaisyGridPoint& p : DaisyGrid(options)) {
    const std::vector<double> hist =
        image.Histogram(x + p.dx, y + p.dy, options.RingSigma(p.level + 1));
    double norm = 0;
    for (double v : hist) norm += v * v;
    norm = std::sqrt(norm);
    for (double v : hist) {
      descriptor.push_back(norm >= options.min_histogram_norm
                               ? static_cast<float>(v / norm)
                               : 0.0f);
    }
  }
  return descriptor;
}

}  // namespace ento3d
