#include "daisy_mvs/photometric_refinement.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>
#include <opencv2/imgproc.hpp>

#include "daisy_mvs/epipolar_matcher.h"

namespace ento3d {
namespace {

// Grey value at continuous position (pixel centres at +0.5), bilinear; false
// outside the image.
bool SampleBilinear(const cv::Mat& gray, double px, double py, float* value) {
  const double ux = px - 0.5, uy = py - 0.5;
  // Far outside (or NaN): no cast of an out-of-range double to int.
  if (!(ux >= 0 && uy >= 0 && ux < gray.cols && uy < gray.rows)) return false;
  const int x0 = static_cast<int>(std::floor(ux)),
            y0 = static_cast<int>(std::floor(uy));
  if (x0 < 0 || y0 < 0 || x0 + 1 >= gray.cols || y0 + 1 >= gray.rows)
    return false;
  const float wx = static_cast<float>(ux - x0),
              wy = static_cast<float>(uy - y0);
  const uint8_t* row0 = gray.ptr<uint8_t>(y0) + x0;
  const uint8_t* row1 = gray.ptr<uint8_t>(y0 + 1) + x0;
  const float top = row0[0] + wx * (row0[1] - row0[0]);
  const float bottom = row1[0] + wx * (row1[1] - row1[0]);
  *value = top + wy * (bottom - top);
  return true;
}

// Normalised cross-correlation of `a` and `b` over the samples where
// `use` is set; 0 when fewer than `min_count` or either is flat.
double MaskedNcc(const std::vector<float>& a, const std::vector<float>& b,
                 const std::vector<uint8_t>& use, int min_count) {
  double sa = 0, sb = 0, saa = 0, sbb = 0, sab = 0;
  int n = 0;
  for (size_t k = 0; k < a.size(); ++k) {
    if (!use[k]) continue;
    const double va = a[k], vb = b[k];
    sa += va;
    sb += vb;
    saa += va * va;
    sbb += vb * vb;
    sab += va * vb;
    ++n;
  }
  if (n < min_count) return 0.0;
  const double a_ss = saa - sa * sa / n, b_ss = sbb - sb * sb / n;
  if (!(a_ss > 1e-6 && b_ss > 1e-6)) return 0.0;
  return (sab - sa * sb / n) / std::sqrt(a_ss * b_ss);
}

bool InMask(const cv::Mat& mask, double px, double py) {
  if (mask.empty()) return true;
  if (!(px >= 0 && py >= 0 && px < mask.cols && py < mask.rows)) return false;
  const int x = static_cast<int>(std::floor(px)),
            y = static_cast<int>(std::floor(py));
  return x >= 0 && y >= 0 && x < mask.cols && y < mask.rows &&
         mask.at<uint8_t>(y, x) != 0;
}

struct NeighbourRays {
  const MvsView* view;
  const cv::Mat* core = nullptr;  // the neighbour's eroded mask
  Eigen::Matrix3d nbr_from_ref;
  Eigen::Vector3d a;               // reference centre, neighbour coords
  std::vector<Eigen::Vector3d> b;  // window rays, neighbour coords
  // Without distortion a point's pixel is K p / z: with ka = K a and
  // kb = K b, a depth step costs two multiply-adds and a division per pixel
  // instead of a camera-model projection.
  bool linear = false;
  Eigen::Matrix3d k;
  Eigen::Vector3d ka;
  std::vector<Eigen::Vector3d> kb;

  // The neighbour's pixel of window pixel `i` at depth `d`; false behind it.
  bool Project(int i, double d, Eigen::Vector2d* px) const {
    if (linear) {
      const Eigen::Vector3d q = ka + d * kb[i];
      if (!(q.z() > 0)) return false;
      *px = q.head<2>() / q.z();
      return true;
    }
    const Eigen::Vector3d p = a + d * b[i];
    if (!(p.z() > 0)) return false;
    *px = view->camera.ImgFromCam(p.head<2>() / p.z());
    return true;
  }
};

}  // namespace

PhotometricRefinementStats RefineDepthsPhotometrically(
    const MvsView& ref, const std::vector<const MvsView*>& neighbours,
    const DaisyMvsOptions& options, const cv::Mat& skip,
    ViewDepth* view_depth) {
  PhotometricRefinementStats stats;
  const int radius = options.ncc_window_radius;
  if (radius <= 0 || neighbours.empty() || view_depth->depth.empty())
    return stats;
  cv::Mat& depth = view_depth->depth;
  const int stride = view_depth->stride;
  const int side = 2 * radius + 1, window = side * side;
  const int half_steps =
      std::max(1, static_cast<int>(std::lround(options.ncc_search_ground_px /
                                               options.ncc_step_ground_px)));
  const double inv_focal = 1.0 / ref.camera.MeanFocalLength();
  const Eigen::Quaterniond world_from_ref =
      ref.cam_from_world.rotation.conjugate();
  const Eigen::Vector3d ref_centre = ref.Centre();
  const double min_ss_per_px =
      options.ncc_min_texture_std * options.ncc_min_texture_std;
  // Fewest window pixels, on the specimen in both views, to correlate.
  const int min_count = std::max(6, (window * 9) / 25);
  // Pixels at the silhouette mix specimen and background, and a silhouette
  // moves with the part's axis, not with its surface: on a leg it would pull
  // the depth behind the surface. Windows use the masks eroded past it.
  auto core_of = [&](const cv::Mat& mask) {
    cv::Mat core;
    if (mask.empty() || options.ncc_silhouette_margin_px <= 0) return mask;
    const int m = options.ncc_silhouette_margin_px;
    cv::erode(mask, core,
              cv::getStructuringElement(cv::MORPH_RECT,
                                        cv::Size(2 * m + 1, 2 * m + 1)));
    return core;
  };
  const cv::Mat ref_core = core_of(ref.mask);
  std::vector<cv::Mat> nbr_core;
  for (const MvsView* v : neighbours) nbr_core.push_back(core_of(v->mask));
  long tried = 0, refined = 0, skipped = 0, untextured = 0, unsupported = 0,
       at_bound = 0;

#pragma omp parallel for schedule(dynamic, 4) reduction(+ : tried, refined, skipped, untextured, unsupported, at_bound)
  for (int r = 0; r < depth.rows; ++r) {
    std::vector<float> a(window), b(window);
    std::vector<uint8_t> in_ref(window), use(window);
    std::vector<NeighbourRays> rays(neighbours.size());
    std::vector<double> cost(2 * half_steps + 1);
    std::vector<int> seen(2 * half_steps + 1);
    for (size_t j = 0; j < neighbours.size(); ++j) {
      rays[j].view = neighbours[j];
      rays[j].core = &nbr_core[j];
      rays[j].nbr_from_ref =
          neighbours[j]->cam_from_world.rotation.toRotationMatrix() *
          world_from_ref.toRotationMatrix();
      rays[j].a = neighbours[j]->cam_from_world * ref_centre;
      rays[j].b.resize(window);
      rays[j].linear = !neighbours[j]->camera.HasDistortion();
      rays[j].k = neighbours[j]->camera.CalibrationMatrix();
      rays[j].ka = rays[j].k * rays[j].a;
      rays[j].kb.resize(window);
    }
    for (int c = 0; c < depth.cols; ++c) {
      const float d0 = depth.at<float>(r, c);
      if (d0 <= 0) continue;
      const int x = c * stride, y = r * stride;
      if (x < radius || y < radius || x + radius >= ref.gray.cols ||
          y + radius >= ref.gray.rows)
        continue;
      ++tried;
      if (!skip.empty() && skip.at<uint8_t>(r, c)) {
        ++skipped;
        continue;
      }
      // Only the specimen's pixels of the window: a window across the
      // silhouette would match the background behind a thin part.
      double sum = 0, sum_sq = 0;
      int on_specimen = 0;
      for (int dy = -radius, k = 0; dy <= radius; ++dy) {
        const uint8_t* row = ref.gray.ptr<uint8_t>(y + dy);
        for (int dx = -radius; dx <= radius; ++dx, ++k) {
          a[k] = row[x + dx];
          in_ref[k] = ref_core.empty() || ref_core.at<uint8_t>(y + dy, x + dx);
          if (!in_ref[k]) continue;
          sum += a[k];
          sum_sq += static_cast<double>(a[k]) * a[k];
          ++on_specimen;
        }
      }
      if (on_specimen < min_count ||
          sum_sq - sum * sum / on_specimen < min_ss_per_px * on_specimen) {
        ++untextured;
        continue;
      }
      for (NeighbourRays& nr : rays) {
        for (int dy = -radius, k = 0; dy <= radius; ++dy) {
          for (int dx = -radius; dx <= radius; ++dx, ++k) {
            nr.b[k] = nr.nbr_from_ref * ref.camera.RayFromPixel(Eigen::Vector2d(
                                            x + dx + 0.5, y + dy + 0.5));
            nr.kb[k] = nr.k * nr.b[k];
          }
        }
      }
      const double step = options.ncc_step_ground_px * d0 * inv_focal;
      int best = -1;
      for (int m = -half_steps; m <= half_steps; ++m) {
        const double d = d0 + m * step;
        double total = 0;
        int count = 0;
        for (const NeighbourRays& nr : rays) {
          int used = 0;
          for (int k = 0; k < window; ++k) {
            use[k] = 0;
            if (!in_ref[k]) continue;
            Eigen::Vector2d px;
            if (!nr.Project(k, d, &px) || !InMask(*nr.core, px.x(), px.y()) ||
                !SampleBilinear(nr.view->gray, px.x(), px.y(), &b[k]))
              continue;
            use[k] = 1;
            ++used;
          }
          if (used < min_count) continue;
          total += 1.0 - MaskedNcc(a, b, use, min_count);
          ++count;
        }
        const int i = m + half_steps;
        seen[i] = count;
        cost[i] = count > 0 ? total / count : 2.0;
        if (count >= 2 && (best < 0 || cost[i] < cost[best])) best = i;
      }
      if (best < 0) {
        ++unsupported;
        continue;
      }
      if (best == 0 || best == 2 * half_steps || seen[best - 1] < 2 ||
          seen[best + 1] < 2) {
        ++at_bound;
        continue;
      }
      const double offset =
          ParabolaOffset(cost[best - 1], cost[best], cost[best + 1]);
      depth.at<float>(r, c) =
          static_cast<float>(d0 + (best - half_steps + offset) * step);
      ++refined;
    }
  }
  stats.depths = tried;
  stats.refined = refined;
  stats.skipped = skipped;
  stats.untextured = untextured;
  stats.unsupported = unsupported;
  stats.at_bound = at_bound;
  return stats;
}

}  // namespace ento3d
