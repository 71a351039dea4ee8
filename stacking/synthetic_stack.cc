#include "stacking/synthetic_stack.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "core/error.h"

namespace ento3d {
namespace {

// Coloured noise at several scales plus sharp-edged discs and bars.
cv::Mat MakeTexture(cv::Size size, cv::RNG& rng) {
  cv::Mat texture(size, CV_32FC3, cv::Scalar(120, 120, 120));
  for (int scale : {16, 6, 2}) {
    cv::Mat small(std::max(2, size.height / scale),
                  std::max(2, size.width / scale), CV_32FC3);
    rng.fill(small, cv::RNG::UNIFORM, -40.0 / std::sqrt(scale),
             40.0 / std::sqrt(scale));
    cv::Mat up;
    cv::resize(small, up, size, 0, 0, cv::INTER_CUBIC);
    texture += up;
  }
  for (int i = 0; i < 25; ++i) {
    const cv::Point centre(rng.uniform(0, size.width),
                           rng.uniform(0, size.height));
    const cv::Scalar colour(rng.uniform(40, 220), rng.uniform(40, 220),
                            rng.uniform(40, 220));
    if (i % 2) {
      cv::circle(texture, centre, rng.uniform(3, 14), colour, cv::FILLED,
                 cv::LINE_AA);
    } else {
      cv::line(texture, centre,
               centre + cv::Point(rng.uniform(-30, 30), rng.uniform(-30, 30)),
               colour, rng.uniform(1, 3), cv::LINE_AA);
    }
  }
  return texture;
}

}  // namespace

SyntheticStack MakeSyntheticStack(const SyntheticStackOptions& o) {
  Require<OptionError>(o.width >= 32 && o.height >= 32 && o.slices >= 1,
                       "MakeSyntheticStack: image of at least 32x32 and one "
                       "slice needed");
  cv::RNG rng(o.seed);
  const cv::Size size(o.width, o.height);
  cv::Mat texture = MakeTexture(size, rng);
  if (o.background_margin > 0) {
    const int mx = static_cast<int>(o.background_margin * o.width);
    const int my = static_cast<int>(o.background_margin * o.height);
    cv::Mat plain(size, CV_32FC3, cv::Scalar(200, 200, 200));
    const cv::Rect middle(mx, my, std::max(1, o.width - 2 * mx),
                          std::max(1, o.height - 2 * my));
    texture(middle).copyTo(plain(middle));
    texture = plain;
  }
  SyntheticStack stack;
  texture.convertTo(stack.truth, CV_8UC3);

  // Depth in slices: a plane tilted across the frame, and a disc standing
  // in front of it (a depth edge).
  stack.focus_slice.create(size, CV_32F);
  const double last = o.slices - 1;
  const cv::Point2d disc(0.62 * o.width, 0.45 * o.height);
  const double disc_radius = 0.18 * o.height;
  for (int y = 0; y < o.height; ++y) {
    for (int x = 0; x < o.width; ++x) {
      double d = last * (0.1 + 0.6 * x / (o.width - 1.0));
      if (std::hypot(x - disc.x, y - disc.y) < disc_radius) d = 0.95 * last;
      stack.focus_slice.at<float>(y, x) = static_cast<float>(d);
    }
  }

  // Blur levels 0..last slices away, blended per pixel.
  std::vector<cv::Mat> levels(o.slices);
  for (int j = 0; j < o.slices; ++j) {
    const double sigma = o.blur_per_slice * j;
    if (sigma < 0.3) {
      levels[j] = texture;
    } else {
      cv::GaussianBlur(texture, levels[j], cv::Size(), sigma, sigma,
                       cv::BORDER_REFLECT);
    }
  }
  const cv::Point2d centre(0.5 * o.width, 0.5 * o.height);
  for (int k = 0; k < o.slices; ++k) {
    cv::Mat blurred(size, CV_32FC3);
    for (int y = 0; y < o.height; ++y) {
      for (int x = 0; x < o.width; ++x) {
        const double distance = std::min(
            last, std::abs(stack.focus_slice.at<float>(y, x) - k * 1.0));
        const int j = static_cast<int>(distance);
        const int j1 = std::min(o.slices - 1, j + 1);
        const float f = static_cast<float>(distance - j);
        blurred.at<cv::Vec3f>(y, x) = (1 - f) * levels[j].at<cv::Vec3f>(y, x) +
                                      f * levels[j1].at<cv::Vec3f>(y, x);
      }
    }
    // Slice k is magnified about the centre, turned and shifted.
    const double scale = std::pow(o.magnification, k);
    const double angle = o.rotation_deg * k * M_PI / 180.0;
    const double a = scale * std::cos(angle), b = scale * std::sin(angle);
    // slice_from_ref maps a reference pixel to where slice k sees it.
    const cv::Matx23d slice_from_ref(
        a, -b, centre.x - a * centre.x + b * centre.y + o.shift_px.x * k, b, a,
        centre.y - b * centre.x - a * centre.y + o.shift_px.y * k);
    stack.slice_from_ref.push_back(slice_from_ref);
    cv::Mat warped;
    cv::warpAffine(blurred, warped, slice_from_ref, size, cv::INTER_CUBIC,
                   cv::BORDER_REFLECT);
    cv::Mat noise(size, CV_32FC3);
    rng.fill(noise, cv::RNG::NORMAL, 0.0, o.noise_sigma);
    warped = warped * (1.0 + o.exposure_step * k) + noise;
    cv::Mat slice;
    warped.convertTo(slice, CV_8UC3);
    stack.slices.push_back(slice);
  }
  return stack;
}

}  // namespace ento3d
