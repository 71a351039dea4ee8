#include "stacking/background_model.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "core/error.h"

namespace ento3d {
namespace {

// Monomials u^i v^j, i + j <= degree, of normalised coordinates in [-1, 1].
std::vector<double> Monomials(double u, double v, int degree) {
  std::vector<double> m;
  for (int total = 0; total <= degree; ++total) {
    for (int i = total; i >= 0; --i) {
      m.push_back(std::pow(u, i) * std::pow(v, total - i));
    }
  }
  return m;
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

struct Polynomial {
  int degree = 0;
  std::vector<cv::Mat> coefficients;  // per channel, column vector

  cv::Vec3d At(double u, double v) const {
    const std::vector<double> m = Monomials(u, v, degree);
    cv::Vec3d c;
    for (int ch = 0; ch < 3; ++ch) {
      double s = 0;
      for (size_t i = 0; i < m.size(); ++i) {
        s += m[i] * coefficients[ch].at<double>(static_cast<int>(i));
      }
      c[ch] = s;
    }
    return c;
  }
};

// Robust least squares on the pixels of `small` where `use` is set.
Polynomial Fit(const cv::Mat& small, const cv::Mat& use, int degree) {
  Polynomial p;
  p.degree = degree;
  const int terms = (degree + 1) * (degree + 2) / 2;
  std::vector<std::vector<double>> basis;
  std::vector<cv::Vec3f> values;
  for (int y = 0; y < small.rows; ++y) {
    for (int x = 0; x < small.cols; ++x) {
      if (!use.at<uchar>(y, x)) continue;
      basis.push_back(Monomials(2.0 * (x + 0.5) / small.cols - 1,
                                2.0 * (y + 0.5) / small.rows - 1, degree));
      values.push_back(small.at<cv::Vec3f>(y, x));
    }
  }
  Require(static_cast<int>(values.size()) >= 3 * terms,
          "background model: too few background pixels to fit (", values.size(),
          "); is the specimen filling the frame?");
  for (int ch = 0; ch < 3; ++ch) {
    std::vector<double> weight(values.size(), 1.0), residual(values.size());
    cv::Mat coefficients = cv::Mat::zeros(terms, 1, CV_64F);
    for (int iteration = 0; iteration < 4; ++iteration) {
      cv::Mat normal = cv::Mat::zeros(terms, terms, CV_64F);
      cv::Mat rhs = cv::Mat::zeros(terms, 1, CV_64F);
      for (size_t i = 0; i < values.size(); ++i) {
        if (weight[i] == 0) continue;
        for (int a = 0; a < terms; ++a) {
          rhs.at<double>(a) += basis[i][a] * values[i][ch];
          for (int b = 0; b < terms; ++b) {
            normal.at<double>(a, b) += basis[i][a] * basis[i][b];
          }
        }
      }
      cv::solve(normal, rhs, coefficients, cv::DECOMP_SVD);
      for (size_t i = 0; i < values.size(); ++i) {
        double f = 0;
        for (int a = 0; a < terms; ++a) {
          f += basis[i][a] * coefficients.at<double>(a);
        }
        residual[i] = std::abs(values[i][ch] - f);
      }
      const double sigma = std::max(0.2, 1.4826 * Median(residual));
      for (size_t i = 0; i < values.size(); ++i) {
        weight[i] = residual[i] < 3 * sigma ? 1.0 : 0.0;
      }
    }
    p.coefficients.push_back(coefficients);
  }
  return p;
}

cv::Mat Evaluate(const Polynomial& p, cv::Size size) {
  // On a coarse grid, then interpolated: the polynomial is smooth.
  const int gw = std::min(size.width, 128), gh = std::min(size.height, 128);
  cv::Mat grid(gh, gw, CV_32FC3);
  for (int y = 0; y < gh; ++y) {
    for (int x = 0; x < gw; ++x) {
      const double u = 2.0 * (x + 0.5) / gw - 1, v = 2.0 * (y + 0.5) / gh - 1;
      grid.at<cv::Vec3f>(y, x) = p.At(u, v);
    }
  }
  cv::Mat full;
  cv::resize(grid, full, size, 0, 0, cv::INTER_CUBIC);
  return full;
}

}  // namespace

bool BackgroundModelOptions::Check(std::string* error) const {
  if (degree < 0 || degree > 6) {
    *error = StrCat("background.degree = ", degree, ": use 0 to 6");
    return false;
  }
  if (!(border_fraction > 0 && border_fraction < 0.5)) {
    *error = StrCat("background.border_fraction = ", border_fraction,
                    ": use more than 0 and less than 0.5");
    return false;
  }
  if (fit_width < 32 || refits < 0) {
    *error = StrCat("background.fit_width = ", fit_width, ", refits = ", refits,
                    ": use a width >= 32 and refits >= 0");
    return false;
  }
  return true;
}

BackgroundModel FitBackgroundModel(const cv::Mat& image,
                                   const cv::Mat& empty_shot,
                                   const BackgroundModelOptions& options) {
  std::string error;
  Require<OptionError>(options.Check(&error), "mask: ", error);
  Require(image.type() == CV_8UC3 && !image.empty(),
          "background model: needs an 8-bit colour image");
  const double scale = std::min(1.0, double(options.fit_width) / image.cols);
  cv::Mat small;
  cv::resize(image, small, cv::Size(), scale, scale, cv::INTER_AREA);
  small.convertTo(small, CV_32FC3);
  const int band =
      std::max(1, static_cast<int>(options.border_fraction *
                                   std::min(small.rows, small.cols)));
  cv::Mat use(small.size(), CV_8U, cv::Scalar(255));
  use(cv::Rect(band, band, small.cols - 2 * band, small.rows - 2 * band))
      .setTo(0);

  BackgroundModel model;
  cv::Mat colour_small;
  if (!empty_shot.empty()) {
    Require(empty_shot.size() == image.size() && empty_shot.type() == CV_8UC3,
            "background model: the empty-background shot is ", empty_shot.cols,
            "x", empty_shot.rows, ", the image ", image.cols, "x", image.rows,
            ": use a shot of the same camera setting");
    cv::Mat shot;
    cv::resize(empty_shot, shot, small.size(), 0, 0, cv::INTER_AREA);
    shot.convertTo(shot, CV_32FC3);
    // Gain per channel from the border (exposure may differ between shots).
    const cv::Scalar a = cv::mean(small, use), b = cv::mean(shot, use);
    cv::Mat full;
    empty_shot.convertTo(full, CV_32FC3);
    cv::GaussianBlur(full, full, cv::Size(), 2.0);
    model.colour = full.mul(cv::Scalar(a[0] / b[0], a[1] / b[1], a[2] / b[2]));
    colour_small = shot.mul(cv::Scalar(a[0] / b[0], a[1] / b[1], a[2] / b[2]));
  } else {
    Polynomial p = Fit(small, use, std::min(options.degree, 2));
    for (int r = 0; r <= options.refits; ++r) {
      colour_small = Evaluate(p, small.size());
      // Background: close to the current fit (the fit's own robust sigma).
      cv::Mat diff;
      cv::absdiff(small, colour_small, diff);
      std::vector<cv::Mat> channels;
      cv::split(diff, channels);
      cv::Mat dist = cv::max(cv::max(channels[0], channels[1]), channels[2]);
      std::vector<double> border;
      for (int y = 0; y < small.rows; ++y) {
        for (int x = 0; x < small.cols; ++x) {
          if (use.at<uchar>(y, x)) border.push_back(dist.at<float>(y, x));
        }
      }
      const double sigma = std::max(0.5, 1.4826 * Median(border));
      use = dist < 3 * sigma;
      // Keep away from the specimen's blurred rim.
      cv::erode(use, use, cv::Mat(), cv::Point(-1, -1), 2);
      if (r < options.refits) p = Fit(small, use, options.degree);
    }
    model.colour = Evaluate(p, image.size());
  }
  model.background_fraction =
      static_cast<double>(cv::countNonZero(use)) / use.total();

  // Residual noise at full resolution on the background pixels.
  cv::Mat use_full;
  cv::resize(use, use_full, image.size(), 0, 0, cv::INTER_NEAREST);
  std::vector<std::vector<double>> residual(3);
  const int step =
      std::max(1, static_cast<int>(std::sqrt(image.total() / 2e5)));
  for (int y = 0; y < image.rows; y += step) {
    for (int x = 0; x < image.cols; x += step) {
      if (!use_full.at<uchar>(y, x)) continue;
      const cv::Vec3b& p = image.at<cv::Vec3b>(y, x);
      const cv::Vec3f& b = model.colour.at<cv::Vec3f>(y, x);
      for (int c = 0; c < 3; ++c) residual[c].push_back(std::abs(p[c] - b[c]));
    }
  }
  for (int c = 0; c < 3; ++c) {
    model.noise_sigma[c] = std::max(0.5, 1.4826 * Median(residual[c]));
  }
  return model;
}

}  // namespace ento3d
