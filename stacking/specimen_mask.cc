#include "stacking/specimen_mask.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "stacking/focus_measure.h"

namespace ento3d {
namespace {

cv::Mat MeasureFocusRatio(const cv::Mat& image) {
  cv::Mat gray;
  cv::cvtColor(image, gray, cv::COLOR_BGR2GRAY);
  gray.convertTo(gray, CV_32F);
  const FocusMeasureOptions options;
  const double floor =
      FocusNoiseFloor(std::max(0.3, EstimateNoiseSigma(gray)), options);
  return FocusMeasure(gray, options) / floor;
}

// Removes the 8-connected parts of `mask` smaller than `min_pixels` that
// lie away from every larger part; returns how many. A small part within
// kFragmentReachPx of a larger one is a piece of the specimen (a faint
// antenna that noise broke into dashes), not dust.
constexpr int kFragmentReachPx = 4;
int DropSmallParts(int min_pixels, cv::Mat* mask) {
  cv::Mat labels, stats, centroids;
  const int n =
      cv::connectedComponentsWithStats(*mask, labels, stats, centroids, 8);
  cv::Mat large(mask->size(), CV_8U, cv::Scalar(0));
  for (int label = 1; label < n; ++label)
    if (stats.at<int>(label, cv::CC_STAT_AREA) >= min_pixels)
      large.setTo(255, labels == label);
  cv::Mat near;
  cv::dilate(large, near,
             cv::getStructuringElement(
                 cv::MORPH_ELLIPSE,
                 cv::Size(2 * kFragmentReachPx + 1, 2 * kFragmentReachPx + 1)));
  int dropped = 0;
  for (int label = 1; label < n; ++label) {
    if (stats.at<int>(label, cv::CC_STAT_AREA) >= min_pixels) continue;
    const cv::Mat part = labels == label;
    if (cv::countNonZero(part & near) > 0) continue;
    mask->setTo(0, part);
    ++dropped;
  }
  return dropped;
}

// Components of `grow` that contain a pixel of `seed`.
cv::Mat Hysteresis(const cv::Mat& seed, const cv::Mat& grow) {
  cv::Mat labels;
  const int n = cv::connectedComponents(grow | seed, labels, 8, CV_32S);
  std::vector<uchar> keep(n, 0);
  for (int y = 0; y < seed.rows; ++y) {
    const uchar* s = seed.ptr<uchar>(y);
    const int* l = labels.ptr<int>(y);
    for (int x = 0; x < seed.cols; ++x) {
      if (s[x]) keep[l[x]] = 1;
    }
  }
  keep[0] = 0;
  cv::Mat out(seed.size(), CV_8U);
  for (int y = 0; y < seed.rows; ++y) {
    const int* l = labels.ptr<int>(y);
    uchar* o = out.ptr<uchar>(y);
    for (int x = 0; x < seed.cols; ++x) o[x] = keep[l[x]] ? 255 : 0;
  }
  return out;
}

// What FillHoles filled: a hole small enough to be texture, a tinted one
// (a membrane or the haze of parts around it), or a tinted one that only a
// membrane can explain.
constexpr uchar kSmallHole = 1;
constexpr uchar kTintedHole = 2;
constexpr uchar kMembrane = 3;

// Fills background components that do not touch the frame's border and
// are small or tinted. The tint is measured away from the hole's outline:
// next to a leg the background is darkened by the leg's own blur (lens,
// sensor low-pass), which would make every narrow gap between two legs look
// like a membrane; a hole too narrow for that is measured along its middle
// (a wing seen flat has cells two or three pixels wide). `holes` gets the
// kind of each filled hole: kMembrane where (with a slice map) it is
// tinted and membrane_depth_share of the mask around it lies
// within haze_min_depth_span slices: the slice in focus there would show a
// gap between those parts as plain background, so a tint that stays is a
// membrane, however faint, and neither haze test may take it. Returns how
// many holes were filled.
int FillHoles(const cv::Mat& evidence, const cv::Mat& slice_map,
              const MaskOptions& options, cv::Mat* mask, cv::Mat* holes) {
  cv::Mat labels, stats, centroids, inset;
  const cv::Mat background = *mask == 0;
  const int n = cv::connectedComponentsWithStats(background, labels, stats,
                                                 centroids, 4, CV_32S);
  cv::distanceTransform(background, inset, cv::DIST_L2, 3);
  // A hole no wider than twice the inset (a narrow wing cell between two
  // veins) is measured along its middle: its pixels farthest from the mask.
  std::vector<float> depth(n, 0.0f);
  for (int y = 0; y < labels.rows; ++y) {
    const int* l = labels.ptr<int>(y);
    const float* d = inset.ptr<float>(y);
    for (int x = 0; x < labels.cols; ++x) {
      depth[l[x]] = std::max(depth[l[x]], d[x]);
    }
  }
  const float inset_px = static_cast<float>(options.hole_inset_px);
  std::vector<double> sum(n, 0.0), count(n, 0.0);
  std::vector<uchar> touches(n, 0);
  for (int y = 0; y < labels.rows; ++y) {
    const int* l = labels.ptr<int>(y);
    const float* e = evidence.ptr<float>(y);
    const float* d = inset.ptr<float>(y);
    for (int x = 0; x < labels.cols; ++x) {
      const float hole_depth = depth[l[x]];
      const bool measured =
          hole_depth > inset_px ? d[x] > inset_px : d[x] >= hole_depth;
      if (measured) {
        sum[l[x]] += e[x];
        count[l[x]] += 1;
      }
      if (x == 0 || y == 0 || x == labels.cols - 1 || y == labels.rows - 1) {
        touches[l[x]] = 1;
      }
    }
  }
  // Depths of the mask pixels beside each hole (each pixel once per hole).
  std::vector<std::vector<float>> border_depths(n);
  if (!slice_map.empty()) {
    for (int y = 0; y < labels.rows; ++y) {
      for (int x = 0; x < labels.cols; ++x) {
        if (labels.at<int>(y, x) != 0) continue;
        int seen[8], count_seen = 0;
        for (int dy = -1; dy <= 1; ++dy) {
          for (int dx = -1; dx <= 1; ++dx) {
            const int yy = y + dy, xx = x + dx;
            if (yy < 0 || xx < 0 || yy >= labels.rows || xx >= labels.cols) {
              continue;
            }
            const int l = labels.at<int>(yy, xx);
            if (l <= 0 ||
                std::find(seen, seen + count_seen, l) != seen + count_seen) {
              continue;
            }
            seen[count_seen++] = l;
            border_depths[l].push_back(slice_map.at<float>(y, x));
          }
        }
      }
    }
  }
  // The largest share of a hole's border within one depth span.
  auto share_at_one_depth = [&](std::vector<float>& depths) {
    if (depths.empty()) return 0.0;
    std::sort(depths.begin(), depths.end());
    size_t best = 0;
    for (size_t i = 0, j = 0; j < depths.size(); ++j) {
      while (depths[j] - depths[i] >= options.haze_min_depth_span) ++i;
      best = std::max(best, j - i + 1);
    }
    return static_cast<double>(best) / depths.size();
  };
  std::vector<uchar> kind(n, 0);
  int filled = 0;
  for (int i = 1; i < n; ++i) {
    if (touches[i]) continue;
    const int area = stats.at<int>(i, cv::CC_STAT_AREA);
    const bool tinted =
        count[i] > 0 && sum[i] / count[i] >= options.hole_fill_distance;
    if (area <= options.max_hole_px || tinted) {
      ++filled;
      if (!tinted) {
        kind[i] = kSmallHole;
      } else if (!slice_map.empty() && share_at_one_depth(border_depths[i]) >=
                                           options.membrane_depth_share) {
        kind[i] = kMembrane;
      } else {
        kind[i] = kTintedHole;
      }
    }
  }
  *holes = cv::Mat(mask->size(), CV_8U);
  for (int y = 0; y < labels.rows; ++y) {
    const int* l = labels.ptr<int>(y);
    uchar* m = mask->ptr<uchar>(y);
    uchar* h = holes->ptr<uchar>(y);
    for (int x = 0; x < labels.cols; ++x) {
      h[x] = kind[l[x]];
      if (h[x]) m[x] = 255;
    }
  }
  return filled;
}

// Pixels in a valley of the evidence: on both sides along some direction
// (within `radius`) there is specimen at least twice as far from the
// background. The narrow background between two legs is darkened by both
// legs' blur (lens, sensor low-pass) and would otherwise join them; a thin
// leg itself is a ridge, never a valley. Small valleys inside the body's
// texture come back as small holes.
cv::Mat EvidenceValleys(const cv::Mat& evidence, int radius, double ratio) {
  cv::Mat valley(evidence.size(), CV_8U, cv::Scalar(0));
  if (radius <= 0) return valley;
  const int directions[4][2] = {{1, 0}, {0, 1}, {1, 1}, {1, -1}};
  auto at = [&](int y, int x) {
    y = std::clamp(y, 0, evidence.rows - 1);
    x = std::clamp(x, 0, evidence.cols - 1);
    return evidence.at<float>(y, x);
  };
  for (int y = 0; y < evidence.rows; ++y) {
    const float* e = evidence.ptr<float>(y);
    uchar* v = valley.ptr<uchar>(y);
    for (int x = 0; x < evidence.cols; ++x) {
      for (const auto& d : directions) {
        float a = 0, b = 0;
        for (int r = 1; r <= radius; ++r) {
          a = std::max(a, at(y + r * d[1], x + r * d[0]));
          b = std::max(b, at(y - r * d[1], x - r * d[0]));
        }
        if (e[x] < ratio * std::min(a, b)) {
          v[x] = 255;
          break;
        }
      }
    }
  }
  return valley;
}

// Outline pixels are mixed pixels (anti-aliasing, defocus, the sensor's
// low-pass): keep one only when it is at least half as far from the
// background as `ratio` times the strongest specimen pixel within `radius` (the
// pixel beside it is often mixed too), i.e. when the specimen covers most of
// it. One pass, so a 1-2 pixel leg (whose pixels are each other's neighbours)
// stays.
int TrimMixedOutline(const cv::Mat& evidence, int radius, double ratio,
                     cv::Mat* mask) {
  const cv::Mat in = mask->clone();
  int trimmed = 0;
  for (int y = 0; y < in.rows; ++y) {
    for (int x = 0; x < in.cols; ++x) {
      if (!in.at<uchar>(y, x)) continue;
      bool outline = false;
      float strongest = 0;
      for (int dy = -radius; dy <= radius; ++dy) {
        for (int dx = -radius; dx <= radius; ++dx) {
          const int yy = y + dy, xx = x + dx;
          if (yy < 0 || xx < 0 || yy >= in.rows || xx >= in.cols) continue;
          if (!in.at<uchar>(yy, xx)) {
            outline |= std::abs(dx) + std::abs(dy) == 1;
          } else {
            strongest = std::max(strongest, evidence.at<float>(yy, xx));
          }
        }
      }
      if (outline && evidence.at<float>(y, x) < ratio * strongest) {
        mask->at<uchar>(y, x) = 0;
        ++trimmed;
      }
    }
  }
  return trimmed;
}

// Pixels whose evidence is under `ratio` of the strongest within `radius`,
// where the parts that outshine them lie at depths `min_span` or more
// slices apart: the haze test of PeelDepthHaze.
cv::Mat DepthHazeCandidates(const cv::Mat& evidence, const cv::Mat& slice_map,
                            const cv::Mat& mask, int radius, double ratio,
                            double min_span) {
  cv::Mat strongest;
  cv::dilate(evidence, strongest,
             cv::getStructuringElement(
                 cv::MORPH_ELLIPSE, cv::Size(2 * radius + 1, 2 * radius + 1)));
  cv::Mat candidate(evidence.size(), CV_8U, cv::Scalar(0));
#pragma omp parallel for schedule(dynamic, 8)
  for (int y = 0; y < evidence.rows; ++y) {
    const float* e = evidence.ptr<float>(y);
    const float* top = strongest.ptr<float>(y);
    const uchar* m = mask.ptr<uchar>(y);
    uchar* c = candidate.ptr<uchar>(y);
    for (int x = 0; x < evidence.cols; ++x) {
      if (!m[x] || e[x] >= ratio * top[x]) continue;
      // The depth range of the pixels that outshine this one.
      const float outshine = static_cast<float>(e[x] / ratio);
      float lo = std::numeric_limits<float>::max();
      float hi = std::numeric_limits<float>::lowest();
      for (int dy = -radius; dy <= radius; ++dy) {
        const int yy = y + dy;
        if (yy < 0 || yy >= evidence.rows) continue;
        const float* ee = evidence.ptr<float>(yy);
        const float* d = slice_map.ptr<float>(yy);
        for (int dx = -radius; dx <= radius; ++dx) {
          const int xx = x + dx;
          if (xx < 0 || xx >= evidence.cols ||
              dx * dx + dy * dy > radius * radius || ee[xx] < outshine) {
            continue;
          }
          lo = std::min(lo, d[xx]);
          hi = std::max(hi, d[xx]);
        }
      }
      if (hi - lo >= min_span) c[x] = 255;
    }
  }
  return candidate;
}

// Defocus haze between parts at different depths: no slice shows it as
// plain background (each one blurs one of the parts over it), so the
// cleanest-slice test keeps it, and next to the parts it is as far from
// the background as a mixed outline pixel. Peels, from the outline and from
// filled holes inwards (never inside a part), the pixels that
// DepthHazeCandidates finds, but not membranes (FillHoles' `holes`).
// Returns how many.
int PeelDepthHaze(const cv::Mat& evidence, const cv::Mat& slice_map,
                  const MaskOptions& options, const cv::Mat& holes,
                  cv::Mat* mask) {
  cv::Mat candidate =
      DepthHazeCandidates(evidence, slice_map, *mask, options.haze_reach_px,
                          options.haze_keep_ratio, options.haze_min_depth_span);
  candidate.setTo(0, holes == kMembrane);
  const int dirs[4][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};
  auto inside = [&](int y, int x) {
    return y >= 0 && x >= 0 && y < mask->rows && x < mask->cols;
  };
  // Layer by layer, so that a pixel is judged once its outer neighbour is
  // gone, as the outline trimming does.
  std::vector<cv::Point> layer;
  for (int y = 0; y < mask->rows; ++y) {
    for (int x = 0; x < mask->cols; ++x) {
      if (!candidate.at<uchar>(y, x)) continue;
      // A hole filled for its tint was background: its haze is peeled from
      // inside it (a small one may be the texture of a part: not from it).
      if (holes.at<uchar>(y, x) == kTintedHole) {
        layer.emplace_back(x, y);
        continue;
      }
      for (const auto& d : dirs) {
        const int yy = y + d[1], xx = x + d[0];
        if (inside(yy, xx) && !mask->at<uchar>(yy, xx)) {
          layer.emplace_back(x, y);
          break;
        }
      }
    }
  }
  int peeled = 0;
  while (!layer.empty()) {
    for (const cv::Point& p : layer) mask->at<uchar>(p) = 0;
    peeled += static_cast<int>(layer.size());
    std::vector<cv::Point> next;
    for (const cv::Point& p : layer) {
      for (const auto& d : dirs) {
        const int yy = p.y + d[1], xx = p.x + d[0];
        if (inside(yy, xx) && mask->at<uchar>(yy, xx) &&
            candidate.at<uchar>(yy, xx)) {
          candidate.at<uchar>(yy, xx) = 0;  // queued once
          next.emplace_back(xx, yy);
        }
      }
    }
    layer.swap(next);
  }
  return peeled;
}

// He, Sun and Tang's guided filter of `p` (CV_32F) with grey guide `I`.
cv::Mat GuidedFilter(const cv::Mat& I, const cv::Mat& p, int radius,
                     double epsilon) {
  const cv::Size box(2 * radius + 1, 2 * radius + 1);
  cv::Mat mean_i, mean_p, mean_ip, mean_ii;
  cv::boxFilter(I, mean_i, CV_32F, box);
  cv::boxFilter(p, mean_p, CV_32F, box);
  cv::boxFilter(I.mul(p), mean_ip, CV_32F, box);
  cv::boxFilter(I.mul(I), mean_ii, CV_32F, box);
  const cv::Mat cov_ip = mean_ip - mean_i.mul(mean_p);
  const cv::Mat var_i = mean_ii - mean_i.mul(mean_i);
  const cv::Mat a = cov_ip / (var_i + epsilon);
  const cv::Mat b = mean_p - a.mul(mean_i);
  cv::Mat mean_a, mean_b;
  cv::boxFilter(a, mean_a, CV_32F, box);
  cv::boxFilter(b, mean_b, CV_32F, box);
  return mean_a.mul(I) + mean_b;
}

}  // namespace

void DescribeOptions(OptionSet<MaskOptions>* set) {
  using O = MaskOptions;
  set->Add("seed-distance", &O::seed_distance,
           "Colour distance (in noise sigmas) that seeds the specimen")
      .Above(0);
  set->Add("grow-distance", &O::grow_distance,
           "Colour distance through which the mask grows from a seed "
           "(at most seed-distance)")
      .Above(0);
  set->Add("min-noise-sigma", &O::min_noise_sigma,
           "Least noise sigma assumed, in grey levels")
      .Above(0);
  set->Add("shadow-min-brightness", &O::shadow_min_brightness,
           "A pixel this bright relative to the background or brighter, with "
           "its chromaticity, may be shadow (1: no shadows)")
      .Above(0)
      .AtMost(1);
  set->Add("texture-focus-ratio", &O::texture_focus_ratio,
           "Focus measure over the noise floor from which a pixel is sharp "
           "texture (never shadow)")
      .Above(1);
  set->Add("valley-radius", &O::valley_radius,
           "Pixels on each side searched for the evidence of two nearby "
           "parts (0: off)")
      .Range(0, 10);
  set->Add("valley-ratio", &O::valley_ratio,
           "Share of both sides' evidence under which a pixel between two "
           "parts is background")
      .AtLeast(0)
      .Below(1);
  set->Add("clean-background-distance", &O::clean_background_distance,
           "RMS distance to the background, in grey levels, within which a "
           "pixel that some slice shows is background (0: off)")
      .Range(0, 100);
  set->Add("outline-trim-radius", &O::outline_trim_radius,
           "Pixels around an outline pixel it is compared with")
      .Range(1, 10);
  set->Add("outline-keep-ratio", &O::outline_keep_ratio,
           "Share of the strongest evidence around it that keeps an outline "
           "pixel")
      .AtLeast(0)
      .Below(1);
  set->Add("outline-trim-passes", &O::outline_trim_passes,
           "Layers of mixed outline pixels peeled at most (0: no trimming)")
      .Range(0, 10);
  set->Add("haze-reach", &O::haze_reach_px,
           "Pixels within which a part's defocus haze is peeled where parts "
           "at different depths meet (from the stack's slice map; 0: off)")
      .Range(0, 30);
  set->Add("haze-keep-ratio", &O::haze_keep_ratio,
           "Share of the strongest evidence within haze-reach under which a "
           "pixel is haze")
      .Above(0)
      .Below(1);
  set->Add("haze-min-depth-span", &O::haze_min_depth_span,
           "Slices apart the outshining parts must lie for a pixel to be haze")
      .Above(0);
  set->Add("membrane-depth-share", &O::membrane_depth_share,
           "Share of the mask around a tinted hole at one depth from which "
           "the hole is a membrane that stays")
      .Above(0)
      .AtMost(1);
  set->Add("hole-fill-distance", &O::hole_fill_distance,
           "Mean evidence (noise sigmas) from which a hole is filled as a "
           "tinted membrane")
      .Above(0);
  set->Add("max-hole", &O::max_hole_px,
           "Holes smaller than this many pixels are filled")
      .AtLeast(0);
  set->Add("hole-inset", &O::hole_inset_px,
           "Pixels from the mask beyond which a hole's tint is measured")
      .AtLeast(0);
  set->Add("guided-radius", &O::guided_radius,
           "Radius of the guided filter that snaps the outline to the "
           "image's edges, in pixels (0: off)")
      .Range(0, 20);
  set->Add("guided-epsilon", &O::guided_epsilon,
           "The guided filter's regularisation (larger: smoother outline)")
      .Above(0);
  set->Add("min-specimen-fraction", &O::min_specimen_fraction,
           "Share of the frame under which a view shows no specimen (an "
           "error for that view)")
      .AtLeast(0)
      .Below(1);
  set->Add("min-part", &O::min_part_px,
           "Parts of the mask smaller than this many pixels, away from the "
           "larger parts, are dropped as dust or debris (0: keep every part)")
      .AtLeast(0);
  set->Include("background", &O::background);
}

bool MaskOptions::Check(std::string* error) const {
  // The declared ranges, the background model's included.
  if (!CheckDeclaredRanges(*this, error)) return false;
  if (grow_distance > seed_distance) {
    *error = StrCat("grow-distance = ", grow_distance,
                    ", seed-distance = ", seed_distance,
                    ": need grow-distance <= seed-distance");
    return false;
  }
  return true;
}

MaskResult ComputeSpecimenMask(const cv::Mat& image, const cv::Mat& focus_ratio,
                               const cv::Mat& empty_shot,
                               const MaskOptions& options,
                               const cv::Mat& cleanest_distance,
                               const cv::Mat& slice_map) {
  std::string error;
  Require<OptionError>(options.Check(&error), "mask: ", error);
  Require(image.type() == CV_8UC3 && !image.empty(),
          "mask: needs an 8-bit colour image");
  Require(focus_ratio.empty() || (focus_ratio.type() == CV_32F &&
                                  focus_ratio.size() == image.size()),
          "mask: the focus map is not CV_32F of the image's size (",
          focus_ratio.cols, "x", focus_ratio.rows, " vs ", image.cols, "x",
          image.rows, "); restack the view or leave the focus map out");
  Require(
      cleanest_distance.empty() || (cleanest_distance.type() == CV_32F &&
                                    cleanest_distance.size() == image.size()),
      "mask: the cleanest-slice map is not CV_32F of the image's size");
  Require(slice_map.empty() ||
              (slice_map.type() == CV_32F && slice_map.size() == image.size()),
          "mask: the slice map is not CV_32F of the image's size");
  const BackgroundModel background =
      FitBackgroundModel(image, empty_shot, options.background);
  const cv::Mat focus =
      focus_ratio.empty() ? MeasureFocusRatio(image) : focus_ratio;
  MaskResult result;
  result.noise_sigma = background.noise_sigma;
  result.evidence.create(image.size(), CV_32F);
  cv::Mat textured = focus > options.texture_focus_ratio;
  int shadows = 0;
  cv::Vec3d inv;
  for (int c = 0; c < 3; ++c) {
    inv[c] = 1 / std::max(options.min_noise_sigma, background.noise_sigma[c]);
  }
#pragma omp parallel for schedule(static) reduction(+ : shadows)
  for (int y = 0; y < image.rows; ++y) {
    const cv::Vec3b* p = image.ptr<cv::Vec3b>(y);
    const cv::Vec3f* b = background.colour.ptr<cv::Vec3f>(y);
    const uchar* t = textured.ptr<uchar>(y);
    float* e = result.evidence.ptr<float>(y);
    for (int x = 0; x < image.cols; ++x) {
      double total = 0, bb = 0, pb = 0;
      for (int c = 0; c < 3; ++c) {
        const double d = (p[x][c] - b[x][c]) * inv[c];
        total += d * d;
        pb += p[x][c] * b[x][c];
        bb += b[x][c] * b[x][c];
      }
      double evidence = std::sqrt(total / 3);
      // Shadow: the background dimmed, same chromaticity, no texture.
      const double brightness = bb > 0 ? pb / bb : 1;
      if (!t[x] && brightness < 1 &&
          brightness >= options.shadow_min_brightness) {
        double chroma = 0;
        for (int c = 0; c < 3; ++c) {
          const double d = (p[x][c] - brightness * b[x][c]) * inv[c];
          chroma += d * d;
        }
        chroma = std::sqrt(chroma / 3);
        if (chroma < options.grow_distance &&
            evidence >= options.grow_distance) {
          ++shadows;
          evidence = chroma;
        }
      }
      e[x] = static_cast<float>(evidence);
    }
  }
  result.shadow_pixels = shadows;

  cv::Mat valley = EvidenceValleys(result.evidence, options.valley_radius,
                                   options.valley_ratio);
  // Haze: neither seeds nor grows, nor is it filled as a tinted hole (it
  // lies between the part and the textured outline of its own blur).
  cv::Mat haze;
  if (!cleanest_distance.empty() && options.clean_background_distance > 0) {
    haze = cleanest_distance < options.clean_background_distance;
    result.haze_pixels = cv::countNonZero(
        haze & ~valley & (result.evidence >= 0.5 * options.grow_distance));
    valley |= haze;
  }
  const cv::Mat seed = (result.evidence >= options.seed_distance) & ~valley;
  // Sharp texture lowers the bar to grow (the focus window is wider than a
  // leg, so texture alone would fatten thin parts).
  const cv::Mat grow =
      ((result.evidence >= options.grow_distance) |
       (textured & (result.evidence >= 0.5 * options.grow_distance))) &
      ~valley;
  cv::Mat mask = Hysteresis(seed, grow);
  // Depth tells membranes and haze apart (haze_reach_px 0: neither).
  const cv::Mat depth = options.haze_reach_px > 0 ? slice_map : cv::Mat();
  cv::Mat holes;
  result.holes_filled =
      FillHoles(result.evidence, depth, options, &mask, &holes);
  if (!haze.empty()) mask.setTo(0, haze & (holes != kMembrane));

  if (options.guided_radius > 0) {
    cv::Mat gray, p;
    cv::cvtColor(image, gray, cv::COLOR_BGR2GRAY);
    gray.convertTo(gray, CV_32F, 1.0 / 255);
    mask.convertTo(p, CV_32F, 1.0 / 255);
    const cv::Mat q =
        GuidedFilter(gray, p, options.guided_radius, options.guided_epsilon);
    // The filter may move the outline by a pixel where the image has an
    // edge, but never removes seeds nor adds pixels without evidence.
    mask = ((q > 0.5f) & grow) | seed | (mask & (q > 0.25f));
  }
  // Haze between parts first: the trimming below judges each outline
  // pixel against its neighbours, and a layer of haze would shelter them.
  if (!depth.empty()) {
    result.depth_haze_pixels =
        PeelDepthHaze(result.evidence, depth, options, holes, &mask);
  }
  // Until no outline pixel is mixed: the guided filter and the growth can
  // leave two layers of mixed pixels, the inner one hidden from one pass.
  for (int pass = 0; pass < options.outline_trim_passes; ++pass) {
    if (TrimMixedOutline(result.evidence, options.outline_trim_radius,
                         options.outline_keep_ratio, &mask) == 0) {
      break;
    }
  }
  if (options.min_part_px > 0)
    result.parts_dropped = DropSmallParts(options.min_part_px, &mask);
  result.mask = mask;
  result.specimen_fraction =
      static_cast<double>(cv::countNonZero(mask)) / mask.total();
  Require(result.specimen_fraction >= options.min_specimen_fraction &&
              result.specimen_fraction > 0,
          "no specimen found: ", cv::countNonZero(mask),
          " pixels differ from the background (is the view empty, or the "
          "specimen the colour of the background?)");
  return result;
}

}  // namespace ento3d
