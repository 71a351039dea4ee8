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

// The border pixels that show the background: flat (no texture around
// them) and of one of the border's dominant flat colours. A specimen that
// touches the frame covers part of the border, and a median over the whole
// border fails once it covers half of it (DTU's objects fill the frame).
// The second colour counts when it holds at least `second_mode_share` of
// the flat border (a table in front of a dark backdrop); each mode gets
// its own seed, the most frequent first.
constexpr int kMinSeedPixels = 200;

std::vector<cv::Mat> PlainBorderSeeds(const cv::Mat& small,
                                      const cv::Mat& border,
                                      double second_mode_share) {
  cv::Mat gray, mean, mean_sq;
  cv::cvtColor(small, gray, cv::COLOR_BGR2GRAY);
  cv::blur(gray, mean, cv::Size(5, 5));
  cv::blur(gray.mul(gray), mean_sq, cv::Size(5, 5));
  cv::Mat deviation;
  cv::sqrt(cv::max(mean_sq - mean.mul(mean), 0.0), deviation);
  // The border's pixels, once: where they are and how textured.
  struct BorderPixel {
    cv::Point at;
    float deviation;
  };
  std::vector<BorderPixel> border_pixels;
  for (int y = 0; y < small.rows; ++y) {
    for (int x = 0; x < small.cols; ++x) {
      if (border.at<uchar>(y, x)) {
        border_pixels.push_back({{x, y}, deviation.at<float>(y, x)});
      }
    }
  }
  if (border_pixels.empty()) return {border.clone()};
  // Flat: within twice the flattest quarter's deviation (noise, vignetting).
  std::vector<float> deviations;
  for (const BorderPixel& p : border_pixels) deviations.push_back(p.deviation);
  std::nth_element(deviations.begin(),
                   deviations.begin() + deviations.size() / 4,
                   deviations.end());
  const float flat_limit = static_cast<float>(
      std::max(2.0, 2.0 * deviations[deviations.size() / 4]));
  // Dominant colours of the flat border pixels: a coarse histogram, 16
  // grey levels per bin and channel; a mode takes its neighbouring bins
  // too (colours near a bin edge).
  constexpr int kBins = 16;
  auto bin_of = [](const cv::Vec3f& c) {
    auto b = [](float v) {
      return std::clamp(static_cast<int>(v) / 16, 0, kBins - 1);
    };
    return cv::Vec3i(b(c[0]), b(c[1]), b(c[2]));
  };
  auto index = [](const cv::Vec3i& b) {
    return (b[0] * kBins + b[1]) * kBins + b[2];
  };
  auto near = [](const cv::Vec3i& a, const cv::Vec3i& b) {
    return std::abs(a[0] - b[0]) <= 1 && std::abs(a[1] - b[1]) <= 1 &&
           std::abs(a[2] - b[2]) <= 1;
  };
  struct FlatPixel {
    cv::Point at;
    cv::Vec3i bin;
  };
  std::vector<FlatPixel> flat;
  std::vector<int> histogram(kBins * kBins * kBins, 0);
  for (const BorderPixel& p : border_pixels) {
    if (p.deviation > flat_limit) continue;
    flat.push_back({p.at, bin_of(small.at<cv::Vec3f>(p.at))});
    ++histogram[index(flat.back().bin)];
  }
  if (flat.empty()) return {border.clone()};
  auto mode_of = [&](const std::vector<int>& h) {
    const int i =
        static_cast<int>(std::max_element(h.begin(), h.end()) - h.begin());
    return cv::Vec3i(i / (kBins * kBins), (i / kBins) % kBins, i % kBins);
  };
  const cv::Vec3i first = mode_of(histogram);
  // The second mode among the flat pixels the first does not take.
  std::vector<int> rest(histogram.size(), 0);
  int rest_count = 0;
  for (const FlatPixel& p : flat) {
    if (near(p.bin, first)) continue;
    ++rest[index(p.bin)];
    ++rest_count;
  }
  // Each flat pixel goes to the first mode near its colour; the first
  // mode's seed excludes nothing, the second's excludes the first's.
  std::vector<cv::Vec3i> modes = {first};
  if (rest_count > 0) modes.push_back(mode_of(rest));
  std::vector<cv::Mat> seeds(modes.size());
  std::vector<int> counts(modes.size(), 0);
  for (cv::Mat& seed : seeds)
    seed = cv::Mat(small.size(), CV_8U, cv::Scalar(0));
  for (const FlatPixel& p : flat) {
    for (size_t m = 0; m < modes.size(); ++m) {
      if (!near(p.bin, modes[m])) continue;
      seeds[m].at<uchar>(p.at) = 255;
      ++counts[m];
      break;
    }
  }
  // Too few to fit a field: the whole border, as before this selection.
  if (counts[0] < kMinSeedPixels) return {border.clone()};
  if (modes.size() > 1 && (counts[1] < second_mode_share * flat.size() ||
                           counts[1] < kMinSeedPixels)) {
    seeds.pop_back();
  }
  return seeds;
}

// Where `other` is nearer to the image's colour than `colour`, takes it.
void NearerColourInto(const cv::Mat& image, const cv::Mat& other,
                      cv::Mat* colour) {
  for (int y = 0; y < image.rows; ++y) {
    const cv::Vec3b* p = image.ptr<cv::Vec3b>(y);
    const cv::Vec3f* o = other.ptr<cv::Vec3f>(y);
    cv::Vec3f* c = colour->ptr<cv::Vec3f>(y);
    for (int x = 0; x < image.cols; ++x) {
      double dc = 0, dother = 0;
      for (int k = 0; k < 3; ++k) {
        dc += (p[x][k] - c[x][k]) * (p[x][k] - c[x][k]);
        dother += (p[x][k] - o[x][k]) * (p[x][k] - o[x][k]);
      }
      if (dother < dc) c[x] = o[x];
    }
  }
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

void DescribeOptions(OptionSet<BackgroundModelOptions>* set) {
  using O = BackgroundModelOptions;
  set->Add("degree", &O::degree,
           "Total degree of the background colour polynomial in x and y")
      .Range(0, 6);
  set->Add("border-fraction", &O::border_fraction,
           "Width of the border band the first fit uses, as a share of the "
           "short side")
      .Above(0)
      .Below(0.5);
  set->Add("fit-width", &O::fit_width,
           "Width of the down-sampled image the fit runs on, in pixels")
      .AtLeast(32);
  set->Add("refits", &O::refits,
           "Refits on the whole frame's background pixels")
      .AtLeast(0);
  set->Add("second-mode-share", &O::second_mode_share,
           "Share of the border that a second background colour needs to "
           "get a field of its own (1: one colour only)")
      .Above(0)
      .AtMost(1);
}

bool BackgroundModelOptions::Check(std::string* error) const {
  return CheckDeclaredRanges(*this, error);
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
    // One smooth field per background colour; where there are two, each
    // pixel is compared with the nearer one.
    const std::vector<cv::Mat> seeds =
        PlainBorderSeeds(small, use, options.second_mode_share);
    cv::Mat all_use(small.size(), CV_8U, cv::Scalar(0));
    for (size_t m = 0; m < seeds.size(); ++m) {
      cv::Mat mode_use = seeds[m];
      Polynomial p = Fit(small, mode_use, std::min(options.degree, 2));
      for (int r = 0; r <= options.refits; ++r) {
        colour_small = Evaluate(p, small.size());
        // Background: close to the current fit (the fit's own robust sigma
        // on the seed).
        cv::Mat diff;
        cv::absdiff(small, colour_small, diff);
        std::vector<cv::Mat> channels;
        cv::split(diff, channels);
        cv::Mat dist = cv::max(cv::max(channels[0], channels[1]), channels[2]);
        std::vector<double> seed_distance;
        for (int y = 0; y < small.rows; ++y) {
          for (int x = 0; x < small.cols; ++x) {
            if (mode_use.at<uchar>(y, x)) {
              seed_distance.push_back(dist.at<float>(y, x));
            }
          }
        }
        const double sigma = std::max(0.5, 1.4826 * Median(seed_distance));
        mode_use = dist < 3 * sigma;
        // Keep away from the specimen's blurred rim.
        cv::erode(mode_use, mode_use, cv::Mat(), cv::Point(-1, -1), 2);
        if (r < options.refits) p = Fit(small, mode_use, options.degree);
      }
      const cv::Mat colour = Evaluate(p, image.size());
      if (m == 0) {
        model.colour = colour;
      } else {
        NearerColourInto(image, colour, &model.colour);
      }
      all_use |= mode_use;
    }
    use = all_use;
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
