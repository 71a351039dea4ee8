#include "daisy_mvs/image_preparation.h"

#include <vector>

#include <opencv2/imgproc.hpp>

namespace ento3d {

cv::Mat RemoveShading(const cv::Mat& gray, double sigma) {
  if (sigma <= 0) return gray;
  cv::Mat value, mean;
  gray.convertTo(value, CV_32F, 1.0, 1.0);
  cv::GaussianBlur(value, mean, cv::Size(0, 0), sigma);
  cv::Mat ratio = value / mean, out;
  ratio.convertTo(out, CV_8U, 96.0, 32.0);  // ratio 1 -> 128
  return out;
}

cv::Mat FillBackground(const cv::Mat& gray, const cv::Mat& mask) {
  if (mask.empty() || cv::countNonZero(mask) == 0) return gray;
  cv::Mat background = mask == 0, distance, labels;
  cv::distanceTransform(background, distance, labels, cv::DIST_L2,
                        cv::DIST_MASK_5, cv::DIST_LABEL_PIXEL);
  // Labels number the zero pixels of `background` (the specimen) 1, 2, ...
  std::vector<cv::Point> specimen_pixel(1);
  for (int y = 0; y < mask.rows; ++y) {
    const int* label = labels.ptr<int>(y);
    const uint8_t* m = mask.ptr<uint8_t>(y);
    for (int x = 0; x < mask.cols; ++x) {
      if (m[x] == 0) continue;
      if (label[x] >= static_cast<int>(specimen_pixel.size()))
        specimen_pixel.resize(label[x] + 1);
      specimen_pixel[label[x]] = {x, y};
    }
  }
  cv::Mat out = gray.clone();
  for (int y = 0; y < mask.rows; ++y) {
    const int* label = labels.ptr<int>(y);
    const uint8_t* m = mask.ptr<uint8_t>(y);
    uint8_t* o = out.ptr<uint8_t>(y);
    for (int x = 0; x < mask.cols; ++x) {
      if (m[x] != 0 || label[x] <= 0 ||
          label[x] >= static_cast<int>(specimen_pixel.size()))
        continue;
      const cv::Point p = specimen_pixel[label[x]];
      o[x] = gray.at<uint8_t>(p.y, p.x);
    }
  }
  return out;
}

cv::Mat TexturedPixels(const cv::Mat& gray, int radius, double min_std,
                       const cv::Mat& mask) {
  if (!(min_std > 0)) return mask;
  cv::Mat value, mean, mean_sq;
  gray.convertTo(value, CV_32F);
  const cv::Size window(2 * radius + 1, 2 * radius + 1);
  cv::blur(value, mean, window, cv::Point(-1, -1), cv::BORDER_REFLECT);
  cv::blur(value.mul(value), mean_sq, window, cv::Point(-1, -1),
           cv::BORDER_REFLECT);
  // Variance below min_std^2 (the difference of two large means can dip
  // just under zero, which also counts as flat).
  const cv::Mat textured = mean_sq - mean.mul(mean) >= min_std * min_std;
  return mask & textured;
}

}  // namespace ento3d
