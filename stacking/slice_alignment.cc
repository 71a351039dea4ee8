#include "stacking/slice_alignment.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "core/error.h"
#include "stacking/focus_measure.h"

namespace ento3d {
namespace {

cv::Matx33d ToHomogeneous(const cv::Matx23d& m) {
  return cv::Matx33d(m(0, 0), m(0, 1), m(0, 2), m(1, 0), m(1, 1), m(1, 2), 0, 0,
                     1);
}

cv::Matx23d FromHomogeneous(const cv::Matx33d& m) {
  return cv::Matx23d(m(0, 0), m(0, 1), m(0, 2), m(1, 0), m(1, 1), m(1, 2));
}

// The closest similarity to an affine map, keeping where the image centre
// goes (least squares over a symmetric region).
cv::Matx23d ProjectToSimilarity(const cv::Matx23d& m, cv::Point2d centre) {
  const double a = 0.5 * (m(0, 0) + m(1, 1));
  const double b = 0.5 * (m(1, 0) - m(0, 1));
  const double cx = m(0, 0) * centre.x + m(0, 1) * centre.y + m(0, 2);
  const double cy = m(1, 0) * centre.x + m(1, 1) * centre.y + m(1, 2);
  return cv::Matx23d(a, -b, cx - (a * centre.x - b * centre.y), b, a,
                     cy - (b * centre.x + a * centre.y));
}

cv::Mat ToFloat(const cv::Mat& gray) {
  Require(gray.channels() == 1, "AlignPair: needs single-channel images");
  cv::Mat f;
  gray.convertTo(f, CV_32F);
  return f;
}

// full -> small pixel coordinates for cv::resize by `scale` (pixel centres:
// x_small = scale (x + 0.5) - 0.5).
cv::Matx23d ScaleMap(double scale) {
  const double offset = 0.5 * scale - 0.5;
  return cv::Matx23d(scale, 0, offset, 0, scale, offset);
}

// Per slice, the pixels with sharp content (focus above the noise floor);
// empty when masking is off.
std::vector<cv::Mat> SharpMasks(const std::vector<cv::Mat>& grays,
                                const AlignOptions& options) {
  std::vector<cv::Mat> masks;
  if (options.focus_mask_ratio <= 0) return masks;
  const FocusMeasureOptions focus;
  for (const cv::Mat& g : grays) {
    const cv::Mat f = ToFloat(g);
    const double floor =
        FocusNoiseFloor(std::max(0.3, EstimateNoiseSigma(f)), focus);
    masks.push_back(FocusMeasure(f, focus) > options.focus_mask_ratio * floor);
  }
  return masks;
}

// How far a refined transform strays from the rail's: relative scale and
// the shift of the image centre (pixels of that level).
bool NearRail(const cv::Matx23d& refined, const cv::Matx23d& rail,
              cv::Size size, double max_deviation) {
  const double ds =
      std::abs(TransformScale(refined) / TransformScale(rail) - 1);
  const cv::Point2d c(0.5 * size.width, 0.5 * size.height);
  const cv::Point2d a(
      refined(0, 0) * c.x + refined(0, 1) * c.y + refined(0, 2),
      refined(1, 0) * c.x + refined(1, 1) * c.y + refined(1, 2));
  const cv::Point2d b(rail(0, 0) * c.x + rail(0, 1) * c.y + rail(0, 2),
                      rail(1, 0) * c.x + rail(1, 1) * c.y + rail(1, 2));
  return ds <= max_deviation &&
         cv::norm(a - b) <= max_deviation * 0.5 * (size.width + size.height);
}

}  // namespace

bool RailGeometry::Valid(int slices) const {
  return focus_distance_mm > 0 && static_cast<int>(rail_mm.size()) == slices;
}

std::vector<SliceFromRef> RailTransforms(const RailGeometry& rail,
                                         int reference, cv::Size size) {
  const int n = static_cast<int>(rail.rail_mm.size());
  Require<OptionError>(
      rail.focus_distance_mm > 0 && reference >= 0 && reference < n,
      "rail geometry: focus distance ", rail.focus_distance_mm,
      " mm, reference slice ", reference, " of ", n, " rail positions");
  const cv::Point2d c =
      rail.principal_point_offset_px +
      cv::Point2d(0.5 * (size.width - 1), 0.5 * (size.height - 1));
  std::vector<SliceFromRef> transforms(n);
  for (int k = 0; k < n; ++k) {
    const double depth =
        rail.focus_distance_mm + rail.rail_mm[k] - rail.rail_mm[reference];
    // Moving backwards past the reference can put the depth behind the
    // reference camera: no usable prediction.
    const double s = depth > 0 ? depth / rail.focus_distance_mm : 1.0;
    transforms[k] = cv::Matx23d(s, 0, c.x * (1 - s), 0, s, c.y * (1 - s));
  }
  return transforms;
}

void DescribeOptions(OptionSet<AlignOptions>* set) {
  using O = AlignOptions;
  set->Add("refine-rail", &O::refine_rail,
           "Refine the rail geometry's transforms by chained ECC between "
           "neighbouring slices");
  set->Add("max-rail-deviation", &O::max_rail_deviation,
           "Largest accepted refinement of a rail transform: relative scale "
           "change, and shift in pixels at the finest ECC level")
      .Above(0);
  set->AddChoice("model", &O::model, {"similarity", "affine"},
                 "Transform per slice: similarity (scale, rotation, shift) "
                 "or affine (also shear)");
  set->AddChoice("chain", &O::chain, {"linear-rail", "chained"},
                 "How the transforms follow from the neighbouring pairs: "
                 "linear-rail (one median increment) or chained");
  set->Add("focus-mask-ratio", &O::focus_mask_ratio,
           "Pair alignment weighs only pixels whose focus is above this "
           "multiple of the noise floor (0: every pixel)")
      .AtLeast(0);
  set->Add("finest-scale", &O::finest_scale,
           "Finest ECC level as a fraction of full resolution")
      .Above(0.05)
      .AtMost(1);
  set->Add("finest-max-width", &O::finest_max_width,
           "Largest width of the finest ECC level, in pixels")
      .AtLeast(32);
  set->Add("coarsest-size", &O::coarsest_size,
           "Short side of the coarsest ECC level, in pixels")
      .AtLeast(16);
  set->Add("max-iterations", &O::max_iterations,
           "Most ECC iterations per level")
      .AtLeast(1);
  set->Add("epsilon", &O::epsilon,
           "ECC's convergence threshold per level (change of the correlation)")
      .Above(0);
  set->Add("gauss-filter-size", &O::gauss_filter_size,
           "Gaussian smoothing inside ECC, in pixels (odd)")
      .AtLeast(1);
}

bool AlignOptions::Check(std::string* error) const {
  if (!CheckDeclaredRanges(*this, error)) return false;
  if (gauss_filter_size % 2 == 0) {
    *error = StrCat("gauss-filter-size = ", gauss_filter_size,
                    ": use an odd size >= 1");
    return false;
  }
  return true;
}

cv::Matx23d ComposeAffine(const cv::Matx23d& outer, const cv::Matx23d& inner) {
  return FromHomogeneous(ToHomogeneous(outer) * ToHomogeneous(inner));
}

cv::Matx23d InvertAffine(const cv::Matx23d& transform) {
  return FromHomogeneous(ToHomogeneous(transform).inv());
}

double AlignmentScale(int width, const AlignOptions& options) {
  return std::min(
      options.finest_scale,
      static_cast<double>(options.finest_max_width) / std::max(1, width));
}

double TransformScale(const cv::Matx23d& t) {
  return std::sqrt(std::abs(t(0, 0) * t(1, 1) - t(0, 1) * t(1, 0)));
}

PairAlignment AlignPair(const cv::Mat& template_image, const cv::Mat& input,
                        const cv::Matx23d& initial, const AlignOptions& options,
                        const cv::Mat& input_mask) {
  std::string error;
  Require<OptionError>(options.Check(&error), "AlignPair: ", error);
  Require(template_image.size() == input.size() && !input.empty(),
          "AlignPair: the two images differ in size");
  std::vector<cv::Mat> templates{ToFloat(template_image)};
  std::vector<cv::Mat> inputs{ToFloat(input)};
  std::vector<cv::Mat> masks{input_mask};
  while (std::min(templates.back().rows, templates.back().cols) / 2 >=
         options.coarsest_size) {
    cv::Mat t, i, m;
    cv::pyrDown(templates.back(), t);
    cv::pyrDown(inputs.back(), i);
    if (!input_mask.empty()) {
      cv::resize(masks.back(), m, i.size(), 0, 0, cv::INTER_AREA);
      m = m > 0;
    }
    templates.push_back(t);
    inputs.push_back(i);
    masks.push_back(m);
  }
  const int levels = static_cast<int>(templates.size());
  const double coarse = std::pow(0.5, levels - 1);
  cv::Matx23d warp = initial;
  warp(0, 2) *= coarse;
  warp(1, 2) *= coarse;
  PairAlignment result;
  result.converged = true;
  const cv::TermCriteria criteria(
      cv::TermCriteria::COUNT | cv::TermCriteria::EPS, options.max_iterations,
      options.epsilon);
  for (int l = levels - 1; l >= 0; --l) {
    cv::Mat warp_f;
    cv::Mat(warp).convertTo(warp_f, CV_32F);
    try {
      // Too few masked pixels for six parameters: use them all.
      const bool use_mask =
          !masks[l].empty() && cv::countNonZero(masks[l]) >= 64;
      result.correlation = cv::findTransformECC(
          templates[l], inputs[l], warp_f, cv::MOTION_AFFINE, criteria,
          use_mask ? masks[l] : cv::Mat(), options.gauss_filter_size);
      for (int e = 0; e < 6; ++e) warp.val[e] = warp_f.at<float>(e / 3, e % 3);
    } catch (const cv::Exception&) {
      // No convergence (e.g. a blank slice): keep the coarser estimate.
      result.converged = false;
    }
    if (options.model == AlignModel::kSimilarity) {
      warp = ProjectToSimilarity(
          warp, cv::Point2d(0.5 * templates[l].cols, 0.5 * templates[l].rows));
    }
    if (l > 0) {
      warp(0, 2) *= 2.0;
      warp(1, 2) *= 2.0;
    }
  }
  result.input_from_template = warp;
  return result;
}

std::vector<SliceFromRef> AlignStackSlices(
    const std::vector<cv::Mat>& gray_slices, int reference, double scale,
    const AlignOptions& options, std::vector<double>* correlations) {
  const int n = static_cast<int>(gray_slices.size());
  Require(n >= 1 && reference >= 0 && reference < n,
          "AlignStackSlices: reference slice ", reference, " outside 0..",
          n - 1);
  const cv::Matx23d identity(1, 0, 0, 0, 1, 0);
  std::vector<cv::Matx23d> small(n, identity);
  if (correlations) correlations->assign(n, 1.0);
  const std::vector<cv::Mat> sharp = SharpMasks(gray_slices, options);
  auto mask = [&](int a, int b) {
    if (sharp.empty()) return cv::Mat();
    cv::Mat m = sharp[a] | sharp[b];
    // The pair is misaligned by up to a few pixels before ECC.
    cv::dilate(m, m, cv::Mat(), cv::Point(-1, -1), 3);
    return m;
  };
  if (options.chain == AlignChain::kLinearRail) {
    // Pairs (k-1 -> k) all estimate the same increment.
    std::vector<std::vector<cv::Matx23d>> increments(1);
    cv::Matx23d step = identity;
    for (int k = 1; k < n; ++k) {
      const PairAlignment pair = AlignPair(gray_slices[k - 1], gray_slices[k],
                                           step, options, mask(k - 1, k));
      step = pair.input_from_template;
      increments[0].push_back(step - identity);
      if (correlations) (*correlations)[k] = pair.correlation;
    }
    if (correlations) (*correlations)[0] = n > 1 ? (*correlations)[1] : 1.0;
    if (n > 1) {
      std::vector<std::vector<cv::Matx23d>> per_pair;
      for (const cv::Matx23d& d : increments[0]) per_pair.push_back({d});
      const cv::Matx23d delta = MedianTransforms(per_pair)[0];
      for (int k = 0; k < n; ++k) small[k] = identity + (k - reference) * delta;
    }
    if (correlations) (*correlations)[reference] = 1.0;
  } else if (options.rail.Valid(n)) {
    // Each pair starts from the rail's increment; a refinement that strays
    // from the rail's prediction is not trusted.
    const cv::Size small_size = gray_slices[reference].size();
    const cv::Size full_size(
        static_cast<int>(std::lround(small_size.width / scale)),
        static_cast<int>(std::lround(small_size.height / scale)));
    const cv::Matx23d to_small = ScaleMap(scale);
    const cv::Matx23d to_full = InvertAffine(to_small);
    std::vector<cv::Matx23d> rail =
        RailTransforms(options.rail, reference, full_size);
    for (cv::Matx23d& m : rail) {
      m = ComposeAffine(to_small, ComposeAffine(m, to_full));
    }
    for (int k = 0; k < n; ++k) small[k] = rail[k];
    if (options.refine_rail) {
      for (int direction : {+1, -1}) {
        for (int k = reference + direction; k >= 0 && k < n; k += direction) {
          const int prev = k - direction;
          const cv::Matx23d init =
              ComposeAffine(rail[k], InvertAffine(rail[prev]));
          const PairAlignment pair = AlignPair(
              gray_slices[prev], gray_slices[k], init, options, mask(prev, k));
          const cv::Matx23d refined =
              ComposeAffine(pair.input_from_template, small[prev]);
          if (pair.converged && NearRail(refined, rail[k], small_size,
                                         options.max_rail_deviation)) {
            small[k] = refined;
          }
          if (correlations) (*correlations)[k] = pair.correlation;
        }
      }
    }
  } else {
    for (int direction : {+1, -1}) {
      cv::Matx23d step = identity;
      for (int k = reference + direction; k >= 0 && k < n; k += direction) {
        const PairAlignment pair =
            AlignPair(gray_slices[k - direction], gray_slices[k], step, options,
                      mask(k - direction, k));
        step = pair.input_from_template;
        small[k] = ComposeAffine(step, small[k - direction]);
        if (correlations) (*correlations)[k] = pair.correlation;
      }
    }
  }
  // Back to full-resolution pixels: full = S^-1 small S.
  const cv::Matx23d to_small = ScaleMap(scale);
  const cv::Matx23d to_full = InvertAffine(to_small);
  std::vector<SliceFromRef> full(n);
  for (int k = 0; k < n; ++k) {
    full[k] = ComposeAffine(to_full, ComposeAffine(small[k], to_small));
  }
  return full;
}

std::vector<SliceFromRef> MedianTransforms(
    const std::vector<std::vector<SliceFromRef>>& per_view) {
  Require(!per_view.empty(), "MedianTransforms: no views");
  const size_t n = per_view[0].size();
  std::vector<SliceFromRef> median(n);
  for (const auto& view : per_view) {
    Require(view.size() == n, "MedianTransforms: views have ", n, " and ",
            view.size(), " slices");
  }
  std::vector<double> values(per_view.size());
  for (size_t k = 0; k < n; ++k) {
    for (int e = 0; e < 6; ++e) {
      for (size_t v = 0; v < per_view.size(); ++v) {
        values[v] = per_view[v][k].val[e];
      }
      std::nth_element(values.begin(), values.begin() + values.size() / 2,
                       values.end());
      median[k].val[e] = values[values.size() / 2];
    }
  }
  return median;
}

cv::Mat ValidRegion(const SliceFromRef& m, cv::Size size, double margin) {
  cv::Mat valid;
  ValidRegionInto(m, size, margin, &valid);
  return valid;
}

void ValidRegionInto(const SliceFromRef& m, cv::Size size, double margin,
                     cv::Mat* valid_out) {
  valid_out->create(size, CV_8U);
  valid_out->setTo(0);
  cv::Mat& valid = *valid_out;
  const double max_x = size.width - 1 - margin,
               max_y = size.height - 1 - margin;
  for (int y = 0; y < size.height; ++y) {
    // Each bound is linear in x: keep c x + d >= 0 for all four.
    double lo = 0, hi = size.width - 1;
    auto keep = [&](double c, double d) {
      if (std::abs(c) < 1e-12) {
        if (d < 0) hi = -1;
      } else if (c > 0) {
        lo = std::max(lo, -d / c);
      } else {
        hi = std::min(hi, -d / c);
      }
    };
    const double bx = m(0, 1) * y + m(0, 2), by = m(1, 1) * y + m(1, 2);
    keep(m(0, 0), bx - margin);
    keep(-m(0, 0), max_x - bx);
    keep(m(1, 0), by - margin);
    keep(-m(1, 0), max_y - by);
    const int x0 = static_cast<int>(std::ceil(lo));
    const int x1 = static_cast<int>(std::floor(hi));
    if (x1 >= x0) valid.row(y).colRange(x0, x1 + 1).setTo(255);
  }
}

}  // namespace ento3d
