#include "stacking/focus_measure.h"

#include <cmath>

#include <opencv2/imgproc.hpp>

#include "core/error.h"

namespace ento3d {

void DescribeOptions(OptionSet<FocusMeasureOptions>* set) {
  using O = FocusMeasureOptions;
  set->Add("presmooth-sigma", &O::presmooth_sigma,
           "Gaussian pre-smoothing before the Laplacian, in pixels (0: none)")
      .Range(0, 5);
  set->Add("window-sigma", &O::window_sigma,
           "Gaussian window the squared Laplacian is summed over, in pixels")
      .Above(0)
      .AtMost(20);
  set->Add("local-sigma", &O::local_sigma,
           "Narrower window whose energy is averaged (geometric mean) with "
           "the wide one, in pixels (0: off; else 0.3 to window-sigma)")
      .AtLeast(0);
}

bool FocusMeasureOptions::Check(std::string* error) const {
  if (!CheckDeclaredRanges(*this, error)) return false;
  if (local_sigma != 0 &&
      !(local_sigma >= 0.3 && local_sigma <= window_sigma)) {
    // One name only: FusionOptions::Check prefixes it with "focus-".
    *error = StrCat("local-sigma = ", local_sigma,
                    ": use 0 (off) or 0.3 pixels up to the window sigma (",
                    window_sigma, ")");
    return false;
  }
  return true;
}

void FocusMeasureInto(const cv::Mat& gray, const FocusMeasureOptions& options,
                      cv::Mat* energy) {
  Require(gray.type() == CV_32F, "FocusMeasure: needs a CV_32F image");
  thread_local cv::Mat smooth, laplacian, local;
  const cv::Mat* source = &gray;
  if (options.presmooth_sigma > 0) {
    cv::GaussianBlur(gray, smooth, cv::Size(), options.presmooth_sigma,
                     options.presmooth_sigma, cv::BORDER_REFLECT);
    source = &smooth;
  }
  cv::Laplacian(*source, laplacian, CV_32F, 1, 1.0, 0.0, cv::BORDER_REFLECT);
  cv::multiply(laplacian, laplacian, laplacian);
  cv::GaussianBlur(laplacian, *energy, cv::Size(), options.window_sigma,
                   options.window_sigma, cv::BORDER_REFLECT);
  if (options.local_sigma > 0) {
    cv::GaussianBlur(laplacian, local, cv::Size(), options.local_sigma,
                     options.local_sigma, cv::BORDER_REFLECT);
    cv::multiply(local, *energy, *energy);
    cv::sqrt(*energy, *energy);
  }
}

cv::Mat FocusMeasure(const cv::Mat& gray, const FocusMeasureOptions& options) {
  cv::Mat energy;
  FocusMeasureInto(gray, options, &energy);
  return energy;
}

double EstimateNoiseSigma(const cv::Mat& gray) {
  Require(gray.type() == CV_32F && gray.rows >= 3 && gray.cols >= 3,
          "EstimateNoiseSigma: needs a CV_32F image of at least 3x3");
  const cv::Matx33f kernel(1, -2, 1, -2, 4, -2, 1, -2, 1);
  thread_local cv::Mat response;
  cv::filter2D(gray, response, CV_32F, kernel);
  const cv::Rect inner(1, 1, gray.cols - 2, gray.rows - 2);
  const double sum = cv::norm(response(inner), cv::NORM_L1);
  return std::sqrt(M_PI / 2.0) * sum / (6.0 * inner.area());
}

double FocusNoiseFloor(double noise_sigma, const FocusMeasureOptions& options) {
  // Measured once on a fixed noise image: the operator is linear before the
  // square, so the floor scales with the variance.
  cv::Mat noise(192, 192, CV_32F);
  cv::RNG rng(12345);
  rng.fill(noise, cv::RNG::NORMAL, 0.0, 1.0);
  const cv::Mat energy = FocusMeasure(noise, options);
  return cv::mean(energy)[0] * noise_sigma * noise_sigma;
}

}  // namespace ento3d
