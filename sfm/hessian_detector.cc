#include "sfm/hessian_detector.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "core/error.h"

namespace ento3d {
namespace {

// Sum of the image over rows [row, row + rows) and cols [col, col + cols),
// clipped to the image; `integral` is CV_64F of size (h + 1) x (w + 1).
double BoxSum(const cv::Mat& integral, int row, int col, int rows, int cols) {
  const int r0 = std::clamp(row, 0, integral.rows - 1);
  const int c0 = std::clamp(col, 0, integral.cols - 1);
  const int r1 = std::clamp(row + rows, 0, integral.rows - 1);
  const int c1 = std::clamp(col + cols, 0, integral.cols - 1);
  return integral.at<double>(r1, c1) - integral.at<double>(r0, c1) -
         integral.at<double>(r1, c0) + integral.at<double>(r0, c0);
}

// det(H) of the box-filter approximation of size `size` at (row, col).
double HessianResponse(const cv::Mat& integral, int row, int col, int size) {
  const int lobe = size / 3;
  const int half = (size - 1) / 2;
  const double inverse_area = 1.0 / (size * size);
  const double dxx =
      (BoxSum(integral, row - lobe + 1, col - half, 2 * lobe - 1, size) -
       3.0 * BoxSum(integral, row - lobe + 1, col - lobe / 2, 2 * lobe - 1,
                    lobe)) *
      inverse_area;
  const double dyy =
      (BoxSum(integral, row - half, col - lobe + 1, size, 2 * lobe - 1) -
       3.0 * BoxSum(integral, row - lobe / 2, col - lobe + 1, lobe,
                    2 * lobe - 1)) *
      inverse_area;
  const double dxy = (BoxSum(integral, row - lobe, col + 1, lobe, lobe) +
                      BoxSum(integral, row + 1, col - lobe, lobe, lobe) -
                      BoxSum(integral, row - lobe, col - lobe, lobe, lobe) -
                      BoxSum(integral, row + 1, col + 1, lobe, lobe)) *
                     inverse_area;
  return dxx * dyy - 0.81 * dxy * dxy;
}

// Vertex offset of the parabola through (-1, a), (0, b), (1, c).
double ParabolaOffset(double a, double b, double c) {
  const double denominator = a - 2.0 * b + c;
  if (std::abs(denominator) < 1e-12) return 0.0;
  return std::clamp(0.5 * (a - c) / denominator, -0.5, 0.5);
}

}  // namespace

bool HessianDetectorOptions::Check(std::string* error) const {
  if (!(threshold >= 0) || !std::isfinite(threshold)) {
    *error = StrCat("hessian threshold ", threshold, " must be >= 0");
    return false;
  }
  if (octaves < 1 || octaves > 6) {
    *error = StrCat("hessian octaves ", octaves, " must be in 1..6");
    return false;
  }
  return true;
}

std::vector<cv::KeyPoint> DetectHessianKeypoints(
    const cv::Mat& gray, const HessianDetectorOptions& options) {
  std::string error;
  Require<OptionError>(options.Check(&error), error);
  Require(!gray.empty() && gray.type() == CV_8UC1,
          "Hessian detector needs a non-empty 8-bit grey image");
  cv::Mat unit;
  gray.convertTo(unit, CV_64F, 1.0 / 255.0);
  cv::Mat integral;
  cv::integral(unit, integral, CV_64F);

  constexpr int kLayers = 4;
  std::vector<cv::KeyPoint> keypoints;
  for (int octave = 0; octave < options.octaves; ++octave) {
    const int step = 1 << octave;
    int sizes[kLayers];
    for (int i = 0; i < kLayers; ++i)
      sizes[i] = 3 * ((2 << octave) * (i + 1) + 1);
    const int margin = sizes[kLayers - 1] / 2 + 1;
    const int rows = (gray.rows - 2 * margin) / step;
    const int cols = (gray.cols - 2 * margin) / step;
    if (rows < 3 || cols < 3) break;
    std::vector<cv::Mat> layers(kLayers);
    for (int i = 0; i < kLayers; ++i) {
      layers[i].create(rows, cols, CV_64F);
      for (int r = 0; r < rows; ++r)
        for (int c = 0; c < cols; ++c)
          layers[i].at<double>(r, c) = HessianResponse(
              integral, margin + r * step, margin + c * step, sizes[i]);
    }
    for (int i = 1; i + 1 < kLayers; ++i) {
      for (int r = 1; r + 1 < rows; ++r) {
        for (int c = 1; c + 1 < cols; ++c) {
          const double value = layers[i].at<double>(r, c);
          if (value <= options.threshold) continue;
          bool is_max = true;
          for (int di = -1; di <= 1 && is_max; ++di)
            for (int dr = -1; dr <= 1 && is_max; ++dr)
              for (int dc = -1; dc <= 1 && is_max; ++dc) {
                if (di == 0 && dr == 0 && dc == 0) continue;
                if (layers[i + di].at<double>(r + dr, c + dc) >= value)
                  is_max = false;
              }
          if (!is_max) continue;
          const auto at = [&](int layer, int rr, int cc) {
            return layers[layer].at<double>(rr, cc);
          };
          const double dc =
              ParabolaOffset(at(i, r, c - 1), value, at(i, r, c + 1));
          const double dr =
              ParabolaOffset(at(i, r - 1, c), value, at(i, r + 1, c));
          const double ds =
              ParabolaOffset(at(i - 1, r, c), value, at(i + 1, r, c));
          const double filter_size =
              sizes[i] + ds * (sizes[i + 1] - sizes[i - 1]) / 2.0;
          cv::KeyPoint kp;
          kp.pt.x = static_cast<float>(margin + (c + dc) * step);
          kp.pt.y = static_cast<float>(margin + (r + dr) * step);
          kp.size = static_cast<float>(2.0 * 1.2 * filter_size / 9.0);
          kp.response = static_cast<float>(value);
          kp.octave = 0;  // descriptors are computed on the full image
          keypoints.push_back(kp);
        }
      }
    }
  }
  return keypoints;
}

}  // namespace ento3d
