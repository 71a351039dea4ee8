#include "stacking/focus_fusion.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "stacking/background_model.h"
#include "stacking/laplacian_pyramid.h"

namespace ento3d {
namespace {

using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// Where flat areas may average slices: 0 near confident pixels (within
// guard_px), rising smoothly to 1 far from them. Computed at a quarter of
// the resolution: it only needs to be smooth.
cv::Mat FlatAreaWeight(const cv::Mat& confidence, double guard_px) {
  const double scale = 0.25;
  cv::Mat small;
  cv::resize(confidence, small, cv::Size(), scale, scale, cv::INTER_AREA);
  cv::Mat near = small > 0.05f;
  const int radius = std::max(1, static_cast<int>(guard_px * scale));
  cv::dilate(near, near,
             cv::getStructuringElement(
                 cv::MORPH_ELLIPSE, cv::Size(2 * radius + 1, 2 * radius + 1)));
  cv::Mat flat;
  near.convertTo(flat, CV_32F, -1.0 / 255.0, 1.0);
  const double sigma = std::max(1.0, radius / 2.0);
  cv::GaussianBlur(flat, flat, cv::Size(), sigma, sigma, cv::BORDER_REPLICATE);
  cv::Mat full;
  cv::resize(flat, full, confidence.size(), 0, 0, cv::INTER_LINEAR);
  return full;
}

// Per-pixel RMS colour distance (grey levels) of a slice to the background
// model, smoothed a little against noise.
void BackgroundDistanceInto(const cv::Mat& image, const cv::Mat& background,
                            cv::Mat* distance) {
  distance->create(image.size(), CV_32F);
#pragma omp parallel for schedule(static)
  for (int y = 0; y < image.rows; ++y) {
    const float* s = image.ptr<float>(y);
    const float* b = background.ptr<float>(y);
    float* d = distance->ptr<float>(y);
    for (int x = 0; x < image.cols; ++x) {
      const float e0 = s[3 * x] - b[3 * x], e1 = s[3 * x + 1] - b[3 * x + 1],
                  e2 = s[3 * x + 2] - b[3 * x + 2];
      d[x] = std::sqrt((e0 * e0 + e1 * e1 + e2 * e2) / 3.0f);
    }
  }
  cv::GaussianBlur(*distance, *distance, cv::Size(), 1.0, 1.0,
                   cv::BORDER_REFLECT);
}

void CheckSlice(const cv::Mat& image, const cv::Mat& valid, cv::Size size,
                int slice) {
  Require(image.type() == CV_32FC3 && image.size() == size, "FuseStack: slice ",
          slice, " is not a CV_32FC3 image of ", size.width, "x", size.height);
  Require(valid.empty() || (valid.type() == CV_8U && valid.size() == size),
          "FuseStack: the valid mask of slice ", slice,
          " is not CV_8U of the image's size");
}

// Where the filtered index kept a pixel's own sharpest slice and both its
// neighbours were measured: the peak of the parabola through the log focus
// of the three (a Gaussian focus curve), within half a slice of it.
void AddSubSlicePeak(const cv::Mat& raw_index, const cv::Mat& filtered_index,
                     const cv::Mat& best_focus, const cv::Mat& focus_before,
                     const cv::Mat& focus_after, cv::Mat* slice_map) {
#pragma omp parallel for schedule(static)
  for (int y = 0; y < slice_map->rows; ++y) {
    const uchar* raw = raw_index.ptr<uchar>(y);
    const uchar* filtered = filtered_index.ptr<uchar>(y);
    const float* centre = best_focus.ptr<float>(y);
    const float* before = focus_before.ptr<float>(y);
    const float* after = focus_after.ptr<float>(y);
    float* map = slice_map->ptr<float>(y);
    for (int x = 0; x < slice_map->cols; ++x) {
      if (raw[x] != filtered[x] || before[x] <= 0 || after[x] <= 0) continue;
      const float l0 = std::log(before[x]), l1 = std::log(centre[x]),
                  l2 = std::log(after[x]);
      const float curvature = l0 - 2.0f * l1 + l2;
      if (curvature >= -1e-6f) continue;  // no peak (flat or rising)
      map[x] += std::clamp(0.5f * (l0 - l2) / curvature, -0.5f, 0.5f);
    }
  }
}

}  // namespace

void DescribeOptions(OptionSet<FusionOptions>* set) {
  using O = FusionOptions;
  set->Include("focus", &O::focus);
  set->Add("median-size", &O::median_size,
           "Side of the median filter of the best-slice index, in pixels "
           "(odd; 1: off)")
      .Range(1, 15);
  set->Add("sub-slice-peak", &O::sub_slice_peak,
           "Refine the sharpest slice to a fraction of a rail step (parabola "
           "through the log focus of it and its neighbours)");
  set->Add("confidence-ratio", &O::confidence_ratio,
           "Focus over the noise floor below which a pixel takes the slice "
           "of confident pixels around it")
      .Range(1, 1000);
  set->Add("slice-sigma", &O::slice_sigma,
           "Blend width around the sharpest slice, in slices")
      .Range(0.2, 10);
  set->Add("flat-slice-sigma", &O::flat_slice_sigma,
           "Blend width in flat areas beyond flat-guard of any texture, in "
           "slices (0: off; else at least slice-sigma)")
      .Range(0, 50);
  set->Add("flat-guard", &O::flat_guard_px,
           "Distance from texture beyond which an area is flat, in pixels")
      .Range(4, 1000);
  set->Add("max-levels", &O::max_levels,
           "Most Laplacian pyramid levels of the blend")
      .Range(1, 16);
  set->Add("background-distance", &O::background_distance,
           "Halo suppression: colour distance to the background model within "
           "which a slice shows plain background, in grey levels (0: off)")
      .Range(0, 100);
  set->Add("background-tolerance", &O::background_tolerance,
           "Halo suppression: fall-off of a slice's weight with its distance "
           "beyond the cleanest slice's, in grey levels")
      .Above(0)
      .AtMost(50);
}

bool FusionOptions::Check(std::string* error) const {
  // The declared ranges, the focus measure's included.
  if (!CheckDeclaredRanges(*this, error)) return false;
  if (!focus.Check(error)) {
    *error = "focus-" + *error;
    return false;
  }
  if (median_size % 2 == 0) {
    *error = StrCat("median-size = ", median_size,
                    ": use an odd size from 1 (off) to 15");
    return false;
  }
  if (flat_slice_sigma != 0 && flat_slice_sigma < slice_sigma) {
    *error = StrCat("flat-slice-sigma = ", flat_slice_sigma,
                    ", slice-sigma = ", slice_sigma,
                    ": use 0 (off) or slice-sigma to 50 slices");
    return false;
  }
  return true;
}

cv::Mat FillByConfidence(const cv::Mat& values, const cv::Mat& weights,
                         float fallback) {
  Require(values.type() == CV_32F && weights.type() == CV_32F &&
              values.size() == weights.size() && !values.empty(),
          "FillByConfidence: needs two CV_32F maps of one size");
  const int levels = PyramidLevelsFor(values.size(), 16, 2);
  Pyramid numerator = BuildGaussianPyramid(values.mul(weights), levels);
  Pyramid denominator = BuildGaussianPyramid(weights, levels);
  auto estimate = [&](int l) {
    cv::Mat est(numerator[l].size(), CV_32F);
    for (int y = 0; y < est.rows; ++y) {
      const float* n = numerator[l].ptr<float>(y);
      const float* d = denominator[l].ptr<float>(y);
      float* e = est.ptr<float>(y);
      for (int x = 0; x < est.cols; ++x) {
        e[x] = d[x] > 1e-6f ? n[x] / d[x] : fallback;
      }
    }
    return est;
  };
  cv::Mat result = estimate(levels - 1);
  cv::Mat up;
  for (int l = levels - 2; l >= 0; --l) {
    cv::pyrUp(result, up, numerator[l].size());
    cv::Mat est = estimate(l);
    const cv::Mat& d = denominator[l];
    // Trust a level's own estimate as far as it has weight behind it; a
    // half-covered neighbourhood already counts as fully covered.
    for (int y = 0; y < est.rows; ++y) {
      float* e = est.ptr<float>(y);
      const float* u = up.ptr<float>(y);
      const float* w = d.ptr<float>(y);
      for (int x = 0; x < est.cols; ++x) {
        const float alpha = std::min(1.0f, 2.0f * w[x]);
        e[x] = alpha * e[x] + (1.0f - alpha) * u[x];
      }
    }
    result = est;
  }
  return result;
}

FusionResult FuseStack(const SliceSource& source,
                       const FusionOptions& options) {
  std::string error;
  Require<OptionError>(options.Check(&error), "FuseStack: ", error);
  Require(source.count >= 1 && source.count <= 255 && source.get,
          "FuseStack: needs 1 to 255 slices, got ", source.count);
  Require(source.size.area() > 0, "FuseStack: empty slice size");
  const cv::Size size = source.size;
  const int n = source.count;
  FusionResult result;
  Clock::time_point start = Clock::now();

  // Pass 1: the sharpest slice per pixel.
  cv::Mat best_focus(size, CV_32F, cv::Scalar(0));
  cv::Mat best_index(size, CV_8U, cv::Scalar(source.reference));
  // The focus of the slices either side of the sharpest one (-1: none), for
  // the sub-slice peak, and that of the previous slice.
  cv::Mat focus_before, focus_after, previous_focus;
  if (options.sub_slice_peak) {
    focus_before.create(size, CV_32F);
    focus_before.setTo(-1);
    focus_after = focus_before.clone();
  }
  std::vector<double> noise;
  cv::Mat image, valid, gray, focus;
  bool suppress_halos = options.background_distance > 0;
  // The background model, each slice's distance to it, the least distance
  // over the slices and that of the sharpest slice.
  cv::Mat background, distance, min_distance, best_distance;
  std::vector<cv::Mat> slice_distances(suppress_halos ? n : 0);
  for (int k = 0; k < n; ++k) {
    source.get(k, &image, &valid);
    CheckSlice(image, valid, size, k);
    if (suppress_halos && k == 0) {
      cv::Mat image8;
      image.convertTo(image8, CV_8UC3);
      const BackgroundModel model =
          FitBackgroundModel(image8, cv::Mat(), BackgroundModelOptions());
      background = model.colour;
      // A border that a smooth field does not fit (texture, clutter, a
      // close-up without background) is no background to show through.
      const double sigma = std::max(
          {model.noise_sigma[0], model.noise_sigma[1], model.noise_sigma[2]});
      suppress_halos = sigma <= 0.5 * options.background_distance;
      min_distance.create(size, CV_32F);
      min_distance.setTo(std::numeric_limits<float>::max());
      best_distance = min_distance.clone();
    }
    if (suppress_halos) {
      BackgroundDistanceInto(image, background, &distance);
      if (!valid.empty())
        distance.setTo(std::numeric_limits<float>::max(), valid == 0);
      cv::min(min_distance, distance, min_distance);
      distance.convertTo(slice_distances[k], CV_8U, kBackgroundDistanceSteps);
    }
    cv::cvtColor(image, gray, cv::COLOR_BGR2GRAY);
    noise.push_back(EstimateNoiseSigma(gray));
    FocusMeasureInto(gray, options.focus, &focus);
#pragma omp parallel for schedule(static)
    for (int y = 0; y < size.height; ++y) {
      float* f = focus.ptr<float>(y);
      const uchar* v = valid.empty() ? nullptr : valid.ptr<uchar>(y);
      const float* d = suppress_halos ? distance.ptr<float>(y) : nullptr;
      float* best_d = suppress_halos ? best_distance.ptr<float>(y) : nullptr;
      float* best = best_focus.ptr<float>(y);
      uchar* index = best_index.ptr<uchar>(y);
      const bool peak = options.sub_slice_peak;
      const float* previous =
          peak && k > 0 ? previous_focus.ptr<float>(y) : nullptr;
      float* before = peak ? focus_before.ptr<float>(y) : nullptr;
      float* after = peak ? focus_after.ptr<float>(y) : nullptr;
      for (int x = 0; x < size.width; ++x) {
        if ((v == nullptr || v[x]) && f[x] > best[x]) {
          best[x] = f[x];
          index[x] = static_cast<uchar>(k);
          if (d != nullptr) best_d[x] = d[x];
          if (peak) {
            before[x] = previous != nullptr ? previous[x] : -1.0f;
            after[x] = -1.0f;
          }
        } else if (peak && k > 0 && index[x] == k - 1) {
          after[x] = v == nullptr || v[x] ? f[x] : -1.0f;
        }
        // Outside this slice's frame its focus says nothing (for the next
        // slice's peak).
        if (peak && v != nullptr && !v[x]) f[x] = -1.0f;
      }
    }
    if (options.sub_slice_peak) std::swap(previous_focus, focus);
  }
  std::nth_element(noise.begin(), noise.begin() + noise.size() / 2,
                   noise.end());
  result.noise_sigma = noise[noise.size() / 2];
  // A noise-free (rendered) stack still has quantisation noise.
  const double floor =
      FocusNoiseFloor(std::max(result.noise_sigma, 0.3), options.focus);
  result.focus_ratio = best_focus / floor;

  cv::Mat raw_index = options.sub_slice_peak ? best_index.clone() : cv::Mat();
  if (options.median_size > 1) {
    cv::medianBlur(best_index, best_index, options.median_size);
  }
  cv::Mat index_float;
  best_index.convertTo(index_float, CV_32F);
  if (options.sub_slice_peak) {
    AddSubSlicePeak(raw_index, best_index, best_focus, focus_before,
                    focus_after, &index_float);
  }
  cv::Mat confidence;
  cv::subtract(result.focus_ratio, options.confidence_ratio, confidence);
  confidence =
      cv::min(cv::max(confidence / options.confidence_ratio, 0.0), 1.0);
  result.confident_fraction =
      static_cast<double>(cv::countNonZero(confidence > 0)) / size.area();
  result.slice_map = FillByConfidence(index_float, confidence,
                                      static_cast<float>(source.reference));
  cv::Mat flat;
  if (options.flat_slice_sigma > 0) {
    flat = FlatAreaWeight(confidence, options.flat_guard_px);
  }
  // Where the background shows (some slice within background_distance of
  // the model) and either no focus says specimen or the sharpest slice
  // shows background too (next to a sharp edge, whose focus spills over):
  // the share of the weights that goes to the cleanest slices, rising from
  // 0 at background_distance to 1 at half of it.
  cv::Mat clean_share;
  if (suppress_halos) {
    const float full = static_cast<float>(0.5 * options.background_distance);
    auto visible = [full](float d) {
      return std::clamp((2.0f * full - d) / full, 0.0f, 1.0f);
    };
    clean_share.create(size, CV_32F);
    for (int y = 0; y < size.height; ++y) {
      const float* d = min_distance.ptr<float>(y);
      const float* d_best = best_distance.ptr<float>(y);
      const float* c = confidence.ptr<float>(y);
      float* share = clean_share.ptr<float>(y);
      for (int x = 0; x < size.width; ++x) {
        const float sharp_is_background = visible(d_best[x]);
        share[x] = visible(d[x]) * (1.0f - c[x] * (1.0f - sharp_is_background));
      }
    }
    result.background_fraction =
        static_cast<double>(cv::countNonZero(clean_share > 0.5f)) / size.area();
  }
  if (suppress_halos) result.cleanest_distance = min_distance;
  result.select_seconds = SecondsSince(start);

  // Pass 2: blend in the Laplacian pyramid.
  start = Clock::now();
  const int levels = PyramidLevelsFor(size, options.max_levels, 16);
  result.levels = levels;
  Pyramid sum(levels), weight_sum(levels);
  {
    cv::Size s = size;
    for (int l = 0; l < levels; ++l) {
      sum[l] = cv::Mat::zeros(s, CV_32FC3);
      weight_sum[l] = cv::Mat::zeros(s, CV_32F);
      s = cv::Size((s.width + 1) / 2, (s.height + 1) / 2);
    }
  }
  cv::Mat weight(size, CV_32F);
  Pyramid bands, weights, scratch;
  for (int k = 0; k < n; ++k) {
    // Weights first: a slice that no pixel selects is not read again.
    float max_weight = 0;
#pragma omp parallel for schedule(static) reduction(max : max_weight)
    for (int y = 0; y < size.height; ++y) {
      const float* d = result.slice_map.ptr<float>(y);
      const float* f = flat.empty() ? nullptr : flat.ptr<float>(y);
      float* w = weight.ptr<float>(y);
      const float slice_sigma = static_cast<float>(options.slice_sigma);
      const float flat_extra =
          static_cast<float>(options.flat_slice_sigma - options.slice_sigma);
      for (int x = 0; x < size.width; ++x) {
        const float sigma =
            f != nullptr ? slice_sigma + f[x] * flat_extra : slice_sigma;
        const float t = (k - d[x]) / sigma;
        // Beyond 6 sigma the weight is nil (and exp the loop's cost).
        w[x] = t * t < 36.0f ? std::exp(-0.5f * t * t) : 0.0f;
        max_weight = std::max(max_weight, w[x]);
      }
    }
    if (suppress_halos) {
      // The share of the cleanest slices, from the distances of pass 1.
      const float inverse_tolerance =
          static_cast<float>(1.0 / options.background_tolerance);
      const cv::Mat& quantised = slice_distances[k];
#pragma omp parallel for schedule(static) reduction(max : max_weight)
      for (int y = 0; y < size.height; ++y) {
        const uchar* q = quantised.ptr<uchar>(y);
        const float* d_min = min_distance.ptr<float>(y);
        const float* share = clean_share.ptr<float>(y);
        float* w = weight.ptr<float>(y);
        for (int x = 0; x < size.width; ++x) {
          if (share[x] <= 0) continue;
          const float t =
              (q[x] / kBackgroundDistanceSteps - d_min[x]) * inverse_tolerance;
          w[x] = (1.0f - share[x]) * w[x] + share[x] * std::exp(-0.5f * t * t);
          max_weight = std::max(max_weight, w[x]);
        }
      }
    }
    if (max_weight < 1e-4f) continue;
    source.get(k, &image, &valid);
    CheckSlice(image, valid, size, k);
    if (!valid.empty()) weight.setTo(0, valid == 0);
    BuildLaplacianPyramidInto(image, levels, &bands, &scratch);
    BuildGaussianPyramidInto(weight, levels, &weights);
    for (int l = 0; l < levels; ++l) {
      const int rows = bands[l].rows, cols = bands[l].cols;
#pragma omp parallel for schedule(static)
      for (int y = 0; y < rows; ++y) {
        const float* b = bands[l].ptr<float>(y);
        const float* w = weights[l].ptr<float>(y);
        float* s = sum[l].ptr<float>(y);
        float* ws = weight_sum[l].ptr<float>(y);
        for (int x = 0; x < cols; ++x) {
          s[3 * x] += w[x] * b[3 * x];
          s[3 * x + 1] += w[x] * b[3 * x + 1];
          s[3 * x + 2] += w[x] * b[3 * x + 2];
          ws[x] += w[x];
        }
      }
    }
  }
  for (int l = 0; l < levels; ++l) {
    const int rows = sum[l].rows, cols = sum[l].cols;
#pragma omp parallel for schedule(static)
    for (int y = 0; y < rows; ++y) {
      float* s = sum[l].ptr<float>(y);
      const float* ws = weight_sum[l].ptr<float>(y);
      for (int x = 0; x < cols; ++x) {
        const float inv = ws[x] > 1e-8f ? 1.0f / ws[x] : 0.0f;
        s[3 * x] *= inv;
        s[3 * x + 1] *= inv;
        s[3 * x + 2] *= inv;
      }
    }
    weight_sum[l].release();
  }
  const cv::Mat fused = CollapseLaplacianPyramid(sum);
  fused.convertTo(result.image, CV_8UC3);  // rounds and saturates
  result.slice_map.convertTo(result.index, CV_16U);
  result.blend_seconds = SecondsSince(start);
  return result;
}

}  // namespace ento3d
