#include "daisy_mvs/epipolar_matcher.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <opencv2/imgproc.hpp>

#include "daisy_mvs/descriptor_distance.h"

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

// Counts a miss when `px` lies on the image but off the mask.
bool OffTheMask(const cv::Mat& mask, double x, double y) {
  if (!(x >= 0 && y >= 0 && x < mask.cols && y < mask.rows)) return false;
  return mask.at<uint8_t>(static_cast<int>(y), static_cast<int>(x)) == 0;
}

// A point in front of the view that projects onto its image, off the mask.
bool OffInView(const SearchCarving::View& v, const Eigen::Vector3d& point) {
  const Eigen::Vector3d p = v.view->cam_from_world * point;
  if (!(p.z() > 0)) return false;
  const Eigen::Vector2d px = v.view->camera.ImgFromCam(p.head<2>() / p.z());
  return OffTheMask(*v.mask, px.x() * v.scale_x, px.y() * v.scale_y);
}

}  // namespace

cv::Mat HullMask(const cv::Mat& dilated_mask) {
  const int factor =
      (dilated_mask.cols + kHullMaskMaxWidth - 1) / kHullMaskMaxWidth;
  if (factor <= 1) return dilated_mask;
  cv::Mat pooled;
  cv::resize(dilated_mask, pooled,
             cv::Size((dilated_mask.cols + factor - 1) / factor,
                      (dilated_mask.rows + factor - 1) / factor),
             0, 0, cv::INTER_AREA);
  return pooled > 0;
}

void SearchCarving::Add(const MvsView& view, const cv::Mat& hull_mask) {
  View v;
  v.view = &view;
  v.mask = &hull_mask;
  v.scale_x = static_cast<double>(hull_mask.cols) / view.camera.width;
  v.scale_y = static_cast<double>(hull_mask.rows) / view.camera.height;
  v.linear = !view.camera.HasDistortion();
  v.k = Eigen::Vector3d(v.scale_x, v.scale_y, 1).asDiagonal() *
        view.camera.CalibrationMatrix();
  views.push_back(v);
}

void SearchCarving::Prepare(const Eigen::Vector3d& origin,
                            const Eigen::Vector3d& direction, Ray* ray) const {
  ray->origin = origin;
  ray->direction = direction;
  ray->pixel_origin.resize(views.size());
  ray->pixel_direction.resize(views.size());
  for (size_t v = 0; v < views.size(); ++v) {
    if (!views[v].linear) continue;
    const Rigid3& cam_from_world = views[v].view->cam_from_world;
    ray->pixel_origin[v] = views[v].k * (cam_from_world * origin);
    ray->pixel_direction[v] =
        views[v].k * (cam_from_world.rotation * direction);
  }
}

bool SearchCarving::Inside(const Ray& ray, double depth) const {
  int misses = 0;
  for (size_t v = 0; v < views.size(); ++v) {
    bool off;
    if (views[v].linear) {
      const Eigen::Vector3d q =
          ray.pixel_origin[v] + depth * ray.pixel_direction[v];
      const double inv_z = 1.0 / q.z();
      off =
          q.z() > 0 && OffTheMask(*views[v].mask, q.x() * inv_z, q.y() * inv_z);
    } else {
      off = OffInView(views[v], ray.origin + depth * ray.direction);
    }
    if (off && ++misses > allowed_misses) return false;
  }
  return true;
}

bool SearchCarving::Inside(const Eigen::Vector3d& world_point) const {
  int misses = 0;
  for (const View& v : views) {
    if (OffInView(v, world_point) && ++misses > allowed_misses) return false;
  }
  return true;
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
  // Per descriptor value: 0xff where its histogram is compared, else 0.
  const uint8_t* keep = nullptr;
  int used = 0, total = 0;

  double Scale(double sum) const { return all ? sum : sum * total / used; }
  // As MaskedDaisyDistanceSquared (the same integer scaling).
  int Distance(const uint8_t* a, const uint8_t* b, int size) const {
    return all ? DaisyDistanceSquared(a, b, size)
               : DaisyDistanceSquaredWhere(a, b, keep, size) * total / used;
  }
};

// `keep` holds the per-value bytes (the descriptor's size) while the result
// is in use.
HistogramMask MakeHistogramMask(const std::vector<DaisyGridPoint>& grid,
                                int orientations, const cv::Mat& mask, int x,
                                int y, std::vector<uint8_t>* keep) {
  HistogramMask hm;
  hm.total = static_cast<int>(grid.size());
  hm.used = hm.total;
  if (mask.empty()) return hm;
  keep->resize(grid.size() * orientations);
  int used = 0;
  for (size_t h = 0; h < grid.size(); ++h) {
    const int gx = x + grid[h].dx, gy = y + grid[h].dy;
    const bool on = gx >= 0 && gy >= 0 && gx < mask.cols && gy < mask.rows &&
                    mask.at<uint8_t>(gy, gx) != 0;
    std::fill_n(keep->begin() + h * orientations, orientations,
                on ? uint8_t{0xff} : uint8_t{0});
    used += on;
  }
  if (used == hm.total || used < HistogramMask::kMinHistograms) return hm;
  hm.all = false;
  hm.keep = keep->data();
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
    corner[k] = nbr.AtLocal(x, y);
    if (corner[k] == nullptr) return false;
  }
  const float w[4] = {static_cast<float>((1 - wx) * (1 - wy)),
                      static_cast<float>(wx * (1 - wy)),
                      static_cast<float>((1 - wx) * wy),
                      static_cast<float>(wx * wy)};
  const float sum = BlendedDaisyDistanceSquared(
      d_ref, corner, w, hm.all ? nullptr : hm.keep, size);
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
                    const SearchCarving& carving,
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
  long pixels = 0, in_range = 0, accepted = 0, samples = 0, carved = 0;
  const bool linear = !neighbour.camera.HasDistortion();
  const std::vector<DaisyGridPoint> grid = DaisyGrid(options.daisy);
  const cv::Mat no_mask;
  const cv::Mat& histogram_mask =
      options.mask_descriptor_histograms ? ref.mask : no_mask;

#pragma omp parallel for schedule(dynamic, 4) reduction(+ : pixels, in_range, accepted, samples, carved)
  for (int r = 0; r < rows; ++r) {
    std::vector<int> distance(options.max_samples);
    std::vector<double> fine;
    std::vector<uint8_t> keep;
    SearchCarving::Ray carve_ray;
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

      if (!carving.empty()) carving.Prepare(ref_centre, ray, &carve_ray);
      const uint8_t* d_ref = ref_desc.At(x, y);
      const HistogramMask hm = MakeHistogramMask(
          grid, options.daisy.orientations, histogram_mask, x, y, &keep);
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
                static_cast<unsigned>(nbr_desc.roi.height)) {
          if (const uint8_t* d_nbr = nbr_desc.AtLocal(lx, ly)) {
            if (carving.empty() ||
                carving.Inside(
                    carve_ray,
                    DepthAt(seg, seg.u0 + (static_cast<double>(k) / (n - 1)) *
                                              delta))) {
              d = hm.Distance(d_ref, d_nbr, size);
              ++samples;
            } else {
              ++carved;
            }
          }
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
    stats->carved += carved;
  }
  return result;
}

}  // namespace ento3d
