#include "synth/image_metrics.h"

#include <cmath>
#include <limits>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "core/error.h"

namespace ento3d {
namespace {

double PeakValue(int depth) {
  switch (depth) {
    case CV_8U:
      return 255.0;
    case CV_16U:
      return 65535.0;
    case CV_32F:
      return 1.0;
  }
  throw Error(StrCat("image metrics: unsupported pixel depth ", depth,
                     " (use 8 or 16-bit unsigned or 32-bit float images)"));
}

// The planes to score, as CV_64F: the channels, or one luminance plane.
std::vector<cv::Mat> Planes(const cv::Mat& image, bool luminance) {
  cv::Mat as_double;
  image.convertTo(as_double, CV_64F);
  std::vector<cv::Mat> planes;
  cv::split(as_double, planes);
  if (!luminance || planes.size() < 3) return planes;
  // OpenCV's order is B, G, R.
  const cv::Mat y = 0.114 * planes[0] + 0.587 * planes[1] + 0.299 * planes[2];
  return {y};
}

// Mean of `map` where `mask` is set (all pixels when it is empty).
double MaskedMean(const cv::Mat& map, const cv::Mat& mask) {
  return cv::mean(map, mask)[0];
}

cv::Mat SsimMap(const cv::Mat& x, const cv::Mat& y, double peak,
                const ImageMetricsOptions& o) {
  const double c1 = std::pow(o.ssim_k1 * peak, 2);
  const double c2 = std::pow(o.ssim_k2 * peak, 2);
  const cv::Size window(o.ssim_window, o.ssim_window);
  auto blur = [&](const cv::Mat& in) {
    cv::Mat out;
    cv::GaussianBlur(in, out, window, o.ssim_sigma, o.ssim_sigma,
                     cv::BORDER_REFLECT);
    return out;
  };
  const cv::Mat mu_x = blur(x), mu_y = blur(y);
  const cv::Mat mu_xx = mu_x.mul(mu_x), mu_yy = mu_y.mul(mu_y);
  const cv::Mat mu_xy = mu_x.mul(mu_y);
  const cv::Mat sigma_xx = blur(x.mul(x)) - mu_xx;
  const cv::Mat sigma_yy = blur(y.mul(y)) - mu_yy;
  const cv::Mat sigma_xy = blur(x.mul(y)) - mu_xy;
  cv::Mat numerator = (2 * mu_xy + c1).mul(2 * sigma_xy + c2);
  cv::Mat denominator = (mu_xx + mu_yy + c1).mul(sigma_xx + sigma_yy + c2);
  cv::Mat ssim;
  cv::divide(numerator, denominator, ssim);
  return ssim;
}

}  // namespace

bool ImageMetricsOptions::Check(std::string* error) const {
  if (ssim_window < 1 || ssim_window % 2 == 0) {
    *error =
        StrCat("ssim_window = ", ssim_window, ": must be odd and positive");
    return false;
  }
  if (!(ssim_sigma > 0.0)) {
    *error = StrCat("ssim_sigma = ", ssim_sigma, ": must be positive");
    return false;
  }
  if (!(ssim_k1 > 0.0) || !(ssim_k2 > 0.0)) {
    *error = StrCat("ssim_k1 = ", ssim_k1, ", ssim_k2 = ", ssim_k2,
                    ": must be positive");
    return false;
  }
  return true;
}

ImageScores CompareImages(const cv::Mat& estimate, const cv::Mat& truth,
                          const cv::Mat& mask,
                          const ImageMetricsOptions& options) {
  std::string why;
  Require<OptionError>(options.Check(&why), "image metrics: ", why);
  Require(!truth.empty(), "image metrics: the true image is empty");
  Require(estimate.size() == truth.size(), "image metrics: the image is ",
          estimate.cols, "x", estimate.rows, " but the truth is ", truth.cols,
          "x", truth.rows);
  Require(estimate.channels() == truth.channels(),
          "image metrics: the image has ", estimate.channels(),
          " channel(s) but the truth has ", truth.channels());
  Require(estimate.depth() == truth.depth(),
          "image metrics: the image and the truth differ in pixel depth");
  cv::Mat binary_mask;
  if (!mask.empty()) {
    Require(mask.size() == truth.size() && mask.type() == CV_8UC1,
            "image metrics: the mask must be 8-bit, one channel, ", truth.cols,
            "x", truth.rows);
    binary_mask = mask != 0;
  }
  const double peak = PeakValue(truth.depth());
  const std::vector<cv::Mat> x = Planes(estimate, options.luminance);
  const std::vector<cv::Mat> y = Planes(truth, options.luminance);
  ImageScores scores;
  scores.pixels =
      binary_mask.empty() ? truth.total() : cv::countNonZero(binary_mask);
  Require(scores.pixels > 0, "image metrics: the mask selects no pixel");
  double mse = 0.0, ssim = 0.0;
  for (size_t c = 0; c < x.size(); ++c) {
    const cv::Mat diff = x[c] - y[c];
    mse += MaskedMean(diff.mul(diff), binary_mask);
    ssim += MaskedMean(SsimMap(x[c], y[c], peak, options), binary_mask);
  }
  scores.mse = mse / x.size();
  scores.ssim = ssim / x.size();
  scores.psnr_db = scores.mse > 0.0
                       ? 10.0 * std::log10(peak * peak / scores.mse)
                       : std::numeric_limits<double>::infinity();
  return scores;
}

}  // namespace ento3d
