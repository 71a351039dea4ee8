#include "synth/render_defocus.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "core/error.h"

namespace ento3d {
namespace {

constexpr int kTile = 16;
// Blur radii are quantised to 1/32 pixel so that each circle's discrete
// area can be tabulated.
constexpr float kRadiusSteps = 32.0f;

inline float Coverage(float radius, float distance) {
  return std::min(1.0f, radius + 0.5f - distance);
}

// Inverse discrete area of the circle of each quantised radius: the sum of
// Coverage over the pixel grid, so that a pixel's spread light sums to 1.
std::vector<float> InverseAreas(float max_radius) {
  std::vector<float> table(
      static_cast<size_t>(std::ceil(max_radius * kRadiusSteps)) + 2);
  for (size_t i = 0; i < table.size(); ++i) {
    const float r = std::max(0.5f, i / kRadiusSteps);
    const int w = static_cast<int>(std::ceil(r + 0.5f));
    double area = 0;
    for (int y = -w; y <= w; ++y) {
      for (int x = -w; x <= w; ++x) {
        area += std::max(0.0f, Coverage(r, std::sqrt(float(x * x + y * y))));
      }
    }
    table[i] = static_cast<float>(1.0 / area);
  }
  return table;
}

bool Fail(std::string* error, const std::string& message) {
  if (error) *error = message;
  return false;
}

}  // namespace

bool DefocusOptions::Check(std::string* error) const {
  if (!(f_number >= 0.5 && f_number <= 128)) {
    return Fail(error, StrCat("defocus.f_number = ", f_number,
                              ": must lie in [0.5, 128]"));
  }
  if (!(lens_focal_length_mm > 0)) {
    return Fail(error, StrCat("defocus.lens_focal_length_mm = ",
                              lens_focal_length_mm, ": must be positive"));
  }
  if (!(focus_distance_mm > 0)) {
    return Fail(error, StrCat("defocus.focus_distance_mm = ", focus_distance_mm,
                              ": must be positive"));
  }
  if (!(max_radius_px >= 1 && max_radius_px <= 200)) {
    return Fail(error, StrCat("defocus.max_radius_px = ", max_radius_px,
                              ": must lie in [1, 200]"));
  }
  return true;
}

double CircleOfConfusionPx(double depth_mm, double focal_length_px,
                           const DefocusOptions& o) {
  const double aperture_mm = o.lens_focal_length_mm / o.f_number;
  return focal_length_px * aperture_mm *
         std::abs(1.0 / o.focus_distance_mm - 1.0 / depth_mm);
}

double DepthOfFieldMm(double focal_length_px, const DefocusOptions& o,
                      double max_coc_px) {
  // |1/F - 1/z| <= c / (focal_px * aperture) on both sides of F.
  const double aperture_mm = o.lens_focal_length_mm / o.f_number;
  const double k = max_coc_px / (focal_length_px * aperture_mm);
  const double inverse_focus = 1.0 / o.focus_distance_mm;
  if (k >= inverse_focus) return std::numeric_limits<double>::infinity();
  return 1.0 / (inverse_focus - k) - 1.0 / (inverse_focus + k);
}

cv::Mat ApplyDefocus(const cv::Mat& sharp, const cv::Mat& depth_mm,
                     double focal_length_px, const DefocusOptions& options,
                     const cv::Vec3f& background) {
  std::string error;
  if (!options.Check(&error)) throw OptionError(error);
  Require<OptionError>(sharp.type() == CV_32FC3 && depth_mm.type() == CV_32F &&
                           sharp.size() == depth_mm.size(),
                       "defocus: needs a CV_32FC3 image and a CV_32F depth "
                       "map of the same size");
  Require<OptionError>(focal_length_px > 0,
                       "defocus: focal length must be positive");
  const int width = sharp.cols, height = sharp.rows;
  const size_t n = static_cast<size_t>(width) * height;
  // Per-pixel depth and blur radius; radius < 0 marks the background.
  std::vector<float> z(n), r(n);
  const int tiles_x = (width + kTile - 1) / kTile;
  const int tiles_y = (height + kTile - 1) / kTile;
  std::vector<float> tile_radius(tiles_x * tiles_y, -1.0f);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const float d = depth_mm.at<float>(y, x);
      const size_t i = static_cast<size_t>(y) * width + x;
      z[i] = d;
      const double radius =
          std::min(options.max_radius_px,
                   0.5 * CircleOfConfusionPx(d, focal_length_px, options));
      r[i] = d > 0 ? std::round(static_cast<float>(radius) * kRadiusSteps) /
                         kRadiusSteps
                   : -1.0f;
      float& t = tile_radius[(y / kTile) * tiles_x + x / kTile];
      t = std::max(t, r[i]);
    }
  }
  // Per tile: the largest radius of a specimen pixel whose circle may reach
  // it (-1: none, the tile is background only).
  std::vector<float> reach(tile_radius.size(), -1.0f);
  for (int ty = 0; ty < tiles_y; ++ty) {
    for (int tx = 0; tx < tiles_x; ++tx) {
      const float radius = tile_radius[ty * tiles_x + tx];
      if (radius < 0) continue;
      const int k = static_cast<int>(std::ceil((radius + 1) / kTile));
      for (int v = std::max(0, ty - k); v <= std::min(tiles_y - 1, ty + k);
           ++v) {
        for (int u = std::max(0, tx - k); u <= std::min(tiles_x - 1, tx + k);
             ++u) {
          float& t = reach[v * tiles_x + u];
          t = std::max(t, radius);
        }
      }
    }
  }

  float max_radius = 0.5f;
  for (float t : tile_radius) max_radius = std::max(max_radius, t);
  const std::vector<float> inverse_area = InverseAreas(max_radius);

  cv::Mat out(height, width, CV_32FC3);
  const cv::Mat input = sharp.isContinuous() ? sharp : sharp.clone();
  const float* color = input.ptr<float>();
#pragma omp parallel for schedule(dynamic, 2)
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const size_t p = static_cast<size_t>(y) * width + x;
      const float tile_reach = reach[(y / kTile) * tiles_x + x / kTile];
      if (tile_reach < 0) {
        out.at<cv::Vec3f>(y, x) = input.at<cv::Vec3f>(y, x);
        continue;
      }
      const int window = static_cast<int>(std::ceil(tile_reach + 0.5f));
      const float zp = z[p], rp = r[p];
      const bool p_is_background = rp < 0;
      // p's own circle: how much of the background its cone of rays sees
      // past the specimen (0 inside the specimen's silhouette).
      const float rp_own = std::max(rp, 0.5f);
      const float own_inverse_area =
          p_is_background
              ? 0.0f
              : inverse_area[static_cast<size_t>(rp_own * kRadiusSteps)];
      float sum[3] = {0, 0, 0}, weight = 0, background_share = 0;
      for (int qy = std::max(0, y - window);
           qy <= std::min(height - 1, y + window); ++qy) {
        const float dy = static_cast<float>(qy - y);
        const size_t row = static_cast<size_t>(qy) * width;
        for (int qx = std::max(0, x - window);
             qx <= std::min(width - 1, x + window); ++qx) {
          const size_t q = row + qx;
          const float dx = static_cast<float>(qx - x);
          if (r[q] < 0) {  // background: added below
            if (!p_is_background) {
              const float d = std::sqrt(dx * dx + dy * dy);
              background_share +=
                  std::max(0.0f, Coverage(rp_own, d)) * own_inverse_area;
            }
            continue;
          }
          const float rq = std::max(r[q], 0.5f);
          const float d2 = dx * dx + dy * dy;
          if (d2 >= (rq + 0.5f) * (rq + 0.5f)) continue;
          const float d = std::sqrt(d2);
          float coverage = Coverage(rq, d);
          // A pixel behind p shows through only as far as p is blurred.
          if (!p_is_background && z[q] > zp) {
            coverage *= std::clamp(rp + 0.5f - d, 0.0f, 1.0f);
            if (coverage <= 0) continue;
          }
          // Each pixel's light spread evenly over its circle.
          const float w =
              coverage * inverse_area[static_cast<size_t>(rq * kRadiusSteps)];
          sum[0] += w * color[3 * q];
          sum[1] += w * color[3 * q + 1];
          sum[2] += w * color[3 * q + 2];
          weight += w;
        }
      }
      cv::Vec3f& o = out.at<cv::Vec3f>(y, x);
      if (p_is_background) {
        if (weight >= 1.0f) {
          for (int k = 0; k < 3; ++k) o[k] = sum[k] / weight;
        } else {
          // The specimen's light covers only part of p: the background
          // fills the rest.
          for (int k = 0; k < 3; ++k) {
            o[k] = sum[k] + (1.0f - weight) * background[k];
          }
        }
      } else {
        // A specimen pixel sees the background only through the part of its
        // own circle that lies outside the silhouette. The light its
        // neighbours do not bring (those just behind it on a slanted
        // surface are attenuated) is the surface's, not the background's:
        // filling it with background brightened every defocused surface.
        const float b = std::min(1.0f, background_share);
        for (int k = 0; k < 3; ++k) {
          o[k] = (1.0f - b) * sum[k] / weight + b * background[k];
        }
      }
    }
  }
  return out;
}

}  // namespace ento3d
