#include "daisy_mvs/epipolar_matcher.h"

#include <cmath>
#include <limits>

namespace ento3d {

bool RayDepthRange(const Eigen::Vector3d& centre,
                   const Eigen::Vector3d& direction,
                   const BoundingSphere& sphere, double* near_depth,
                   double* far_depth) {
  const Eigen::Vector3d offset = centre - sphere.centre;
  const double a = direction.squaredNorm();
  const double b = 2.0 * direction.dot(offset);
  const double c = offset.squaredNorm() - sphere.radius * sphere.radius;
  const double discriminant = b * b - 4 * a * c;
  if (discriminant <= 0) return false;
  const double root = std::sqrt(discriminant);
  *near_depth = std::max((-b - root) / (2 * a), 1e-9);
  *far_depth = (-b + root) / (2 * a);
  return *far_depth > *near_depth;
}

namespace {

constexpr int kInvalidDistance = std::numeric_limits<int>::max();

// The epipolar segment of one reference ray in the neighbour, in the
// neighbour's normalised coordinates: point(s) = u0 + s (u1 - u0).
struct Segment {
  Eigen::Vector3d a, b;  // ray in neighbour camera coordinates: a + depth * b
  Eigen::Vector2d u0, u1;
  int axis = 0;  // coordinate used to recover depth from a point
};

double DepthAt(const Segment& seg, const Eigen::Vector2d& u) {
  const int k = seg.axis;
  return (seg.a[k] - u[k] * seg.a.z()) / (u[k] * seg.b.z() - seg.b[k]);
}

// Which histograms of a reference descriptor are compared: those whose grid
// point lies on the specimen (the reference's mask), so that a thin part's
// descriptor is not matched by the background around it. All of them when
// the mask is empty, full, or leaves fewer than kMinHistograms.
struct HistogramMask {
  static constexpr int kMinHistograms = 9;
  bool all = true;
  uint64_t bits = ~uint64_t{0};
  int used = 0, total = 0, orientations = 1;

  bool Uses(int value_index) const {
    return all || ((bits >> (value_index / orientations)) & 1);
  }
  double Scale(double sum) const { return all ? sum : sum * total / used; }
  int Distance(const uint8_t* a, const uint8_t* b, int size) const {
    return all ? DaisyDistanceSquared(a, b, size)
               : MaskedDaisyDistanceSquared(a, b, total, orientations, bits,
                                            used);
  }
};

HistogramMask MakeHistogramMask(const std::vector<DaisyGridPoint>& grid,
                                int orientations, const cv::Mat& mask, int x,
                                int y) {
  HistogramMask hm;
  hm.total = static_cast<int>(grid.size());
  hm.used = hm.total;
  hm.orientations = orientations;
  if (mask.empty() || grid.size() > 64) return hm;
  uint64_t bits = 0;
  int used = 0;
  for (size_t h = 0; h < grid.size(); ++h) {
    const int gx = x + grid[h].dx, gy = y + grid[h].dy;
    if (gx >= 0 && gy >= 0 && gx < mask.cols && gy < mask.rows &&
        mask.at<uint8_t>(gy, gx) != 0) {
      bits |= uint64_t{1} << h;
      ++used;
    }
  }
  if (used == hm.total || used < HistogramMask::kMinHistograms) return hm;
  hm.all = false;
  hm.bits = bits;
  hm.used = used;
  return hm;
}

// Squared distance (units of (1/255)^2) between the reference descriptor and
// the neighbour's descriptor bilinearly interpolated at continuous image
// position `px` (pixel centres at +0.5); false when a corner is missing.
// Histograms outside the mask are left out (HistogramMask), scaled as
// MaskedDaisyDistanceSquared.
bool InterpolatedDistance(const uint8_t* d_ref, const DenseDaisy& nbr,
                          const Eigen::Vector2d& px, const HistogramMask& hm,
                          double* distance) {
  const double ux = px.x() - 0.5 - nbr.roi.x, uy = px.y() - 0.5 - nbr.roi.y;
  const int x0 = static_cast<int>(std::floor(ux)),
            y0 = static_cast<int>(std::floor(uy));
  if (x0 < 0 || y0 < 0 || x0 + 1 >= nbr.roi.width || y0 + 1 >= nbr.roi.height)
    return false;
  const double wx = ux - x0, wy = uy - y0;
  const int size = nbr.descriptor_size;
  const uint8_t* corner[4];
  for (int k = 0; k < 4; ++k) {
    const int x = x0 + (k & 1), y = y0 + (k >> 1);
    if (nbr.valid.at<uint8_t>(y, x) == 0) return false;
    corner[k] =
        nbr.data.data() + (static_cast<size_t>(y) * nbr.roi.width + x) * size;
  }
  const float w[4] = {static_cast<float>((1 - wx) * (1 - wy)),
                      static_cast<float>(wx * (1 - wy)),
                      static_cast<float>((1 - wx) * wy),
                      static_cast<float>(wx * wy)};
  float sum = 0;
  for (int i = 0; i < size; ++i) {
    if (!hm.Uses(i)) continue;
    const float v = w[0] * corner[0][i] + w[1] * corner[1][i] +
                    w[2] * corner[2][i] + w[3] * corner[3][i];
    const float d = static_cast<float>(d_ref[i]) - v;
    sum += d * d;
  }
  *distance = hm.Scale(sum);
  return true;
}

}  // namespace

double ParabolaOffset(double before, double middle, double after) {
  const double curvature = before - 2 * middle + after;
  if (!(curvature > 0)) return 0.0;
  return std::clamp(0.5 * (before - after) / curvature, -0.5, 0.5);
}

PairDepth MatchPair(const MvsView& ref, const DenseDaisy& ref_desc,
                    const cv::Mat& ref_mask, const MvsView& neighbour,
                    const DenseDaisy& nbr_desc, const BoundingSphere& sphere,
                    const DaisyMvsOptions& options, PairMatchStats* stats) {
  const int stride = options.stride;
  const int rows = (ref.gray.rows + stride - 1) / stride;
  const int cols = (ref.gray.cols + stride - 1) / stride;
  PairDepth result;
  result.depth = cv::Mat::zeros(rows, cols, CV_32F);
  result.ratio = cv::Mat::zeros(rows, cols, CV_32F);

  const Eigen::Vector3d ref_centre = ref.Centre();
  const Eigen::Quaterniond world_from_ref =
      ref.cam_from_world.rotation.conjugate();
  const Rigid3& nbr_from_world = neighbour.cam_from_world;
  const Eigen::Vector3d a = nbr_from_world * ref_centre;
  const int size = ref_desc.descriptor_size;
  const double inv_scale = 1.0 / (255.0 * 255.0);
  const double inv_sigma = 1.0 / options.score_sigma;
  const double log_ratio = std::log(options.ratio_threshold);
  long pixels = 0, in_range = 0, accepted = 0, samples = 0;
  bool linear = true;
  for (double extra : neighbour.camera.ExtraParams()) linear &= extra == 0.0;
  const std::vector<DaisyGridPoint> grid = DaisyGrid(options.daisy);
  const cv::Mat no_mask;
  const cv::Mat& histogram_mask =
      options.mask_descriptor_histograms ? ref.mask : no_mask;

#pragma omp parallel for schedule(dynamic, 4) reduction(+ : pixels, in_range, accepted, samples)
  for (int r = 0; r < rows; ++r) {
    std::vector<int> distance(options.max_samples);
    std::vector<double> fine;
    const uint8_t* mask_row = ref_mask.ptr<uint8_t>(r * stride);
    for (int c = 0; c < cols; ++c) {
      const int x = c * stride, y = r * stride;
      if (mask_row[x] == 0 || !ref_desc.Contains(x, y)) continue;
      ++pixels;
      const Eigen::Vector3d ray_in_ref =
          ref.camera.RayFromPixel(Eigen::Vector2d(x + 0.5, y + 0.5));
      const Eigen::Vector3d ray = world_from_ref * ray_in_ref;
      double near_depth, far_depth;
      if (!RayDepthRange(ref_centre, ray, sphere, &near_depth, &far_depth))
        continue;
      Segment seg;
      seg.a = a;
      seg.b = nbr_from_world.rotation * ray;
      // Keep the part of the segment in front of the neighbour.
      const double kMinZ = 1e-6;
      if (seg.b.z() < 0)
        far_depth = std::min(far_depth, (kMinZ - a.z()) / seg.b.z());
      if (seg.b.z() > 0)
        near_depth = std::max(near_depth, (kMinZ - a.z()) / seg.b.z());
      if (!(far_depth > near_depth)) continue;
      ++in_range;
      const Eigen::Vector3d p0 = a + near_depth * seg.b,
                            p1 = a + far_depth * seg.b;
      seg.u0 = p0.head<2>() / p0.z();
      seg.u1 = p1.head<2>() / p1.z();
      const Eigen::Vector2d delta = seg.u1 - seg.u0;
      seg.axis = std::abs(delta.x()) >= std::abs(delta.y()) ? 0 : 1;
      const double length_px = (neighbour.camera.ImgFromCam(seg.u1) -
                                neighbour.camera.ImgFromCam(seg.u0))
                                   .norm();
      const int n = std::clamp(
          static_cast<int>(std::ceil(length_px / options.sample_step_px)) + 1,
          2, options.max_samples);

      const uint8_t* d_ref = ref_desc.At(x, y);
      const HistogramMask hm = MakeHistogramMask(
          grid, options.daisy.orientations, histogram_mask, x, y);
      const Eigen::Vector2d px0 = neighbour.camera.ImgFromCam(seg.u0);
      const Eigen::Vector2d px_step =
          (neighbour.camera.ImgFromCam(seg.u1) - px0) / (n - 1);
      int best = -1, best_distance = kInvalidDistance;
      for (int k = 0; k < n; ++k) {
        // Without distortion the epipolar line is straight in pixels too.
        const Eigen::Vector2d px =
            linear ? Eigen::Vector2d(px0 + k * px_step)
                   : neighbour.camera.ImgFromCam(
                         seg.u0 + (static_cast<double>(k) / (n - 1)) * delta);
        const int lx = static_cast<int>(std::floor(px.x())) - nbr_desc.roi.x;
        const int ly = static_cast<int>(std::floor(px.y())) - nbr_desc.roi.y;
        int d = kInvalidDistance;
        if (static_cast<unsigned>(lx) <
                static_cast<unsigned>(nbr_desc.roi.width) &&
            static_cast<unsigned>(ly) <
                static_cast<unsigned>(nbr_desc.roi.height) &&
            nbr_desc.valid.at<uint8_t>(ly, lx) != 0) {
          d = hm.Distance(
              d_ref,
              nbr_desc.data.data() +
                  (static_cast<size_t>(ly) * nbr_desc.roi.width + lx) * size,
              size);
          ++samples;
        }
        distance[k] = d;
        if (d < best_distance) {
          best_distance = d;
          best = k;
        }
      }
      if (best < 0) continue;
      int second = kInvalidDistance;
      for (int k = 0; k < n; ++k) {
        if (std::abs(k - best) > options.second_best_exclusion)
          second = std::min(second, distance[k]);
      }
      // S_best / S_second = exp((D2^2 - D1^2) / sigma).
      const double log_score_ratio =
          second == kInvalidDistance
              ? std::numeric_limits<double>::infinity()
              : (second - best_distance) * inv_scale * inv_sigma;
      if (!(log_score_ratio > log_ratio)) continue;

      // Sub-sample position s (in samples): a parabola through the
      // neighbouring distances, then a finer search with interpolated
      // descriptors around it (nearest-pixel samples are off by up to half a
      // pixel across the line, which biases the coarse parabola).
      auto px_at = [&](double s) -> Eigen::Vector2d {
        return linear ? Eigen::Vector2d(px0 + s * px_step)
                      : neighbour.camera.ImgFromCam(seg.u0 +
                                                    (s / (n - 1)) * delta);
      };
      double s_best = best;
      if (best > 0 && best + 1 < n && distance[best - 1] != kInvalidDistance &&
          distance[best + 1] != kInvalidDistance) {
        s_best += ParabolaOffset(distance[best - 1], distance[best],
                                 distance[best + 1]);
      }
      const int steps = options.refinement_steps;
      if (steps > 0) {
        // Samples at s_best + k h for k in [-steps, steps], h = 1 / steps.
        const double h = 1.0 / steps;
        fine.assign(2 * steps + 1, -1.0);
        int fine_best = -1;
        for (int k = -steps; k <= steps; ++k) {
          const double s = s_best + k * h;
          if (s < 0 || s > n - 1) continue;
          double d;
          if (!InterpolatedDistance(d_ref, nbr_desc, px_at(s), hm, &d))
            continue;
          fine[k + steps] = d;
          if (fine_best < 0 || d < fine[fine_best]) fine_best = k + steps;
        }
        if (fine_best >= 0) {
          double s = s_best + (fine_best - steps) * h;
          if (fine_best > 0 && fine_best < 2 * steps &&
              fine[fine_best - 1] >= 0 && fine[fine_best + 1] >= 0) {
            s += h * ParabolaOffset(fine[fine_best - 1], fine[fine_best],
                                    fine[fine_best + 1]);
          }
          s_best = s;
        }
      }
      const Eigen::Vector2d u = seg.u0 + (s_best / (n - 1)) * delta;
      const double depth = DepthAt(seg, u);
      if (!(depth > 0) || !std::isfinite(depth)) continue;
      result.depth.at<float>(r, c) = static_cast<float>(depth);
      result.ratio.at<float>(r, c) =
          static_cast<float>(std::isinf(log_score_ratio)
                                 ? 1e6
                                 : std::exp(std::min(log_score_ratio, 13.0)));
      ++accepted;
    }
  }
  if (stats != nullptr) {
    stats->pixels += pixels;
    stats->pixels_in_range += in_range;
    stats->accepted += accepted;
    stats->samples += samples;
  }
  return result;
}

}  // namespace ento3d
