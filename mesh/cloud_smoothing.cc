// Jet smoothing, as CGAL's jet_smooth_point_set (each point projected onto
// the degree-2 jet fitted to its neighbours), written with fixed-size Eigen
// types and run in parallel with OpenMP. CGAL's Monge fit works on
// heap-allocated dynamic matrices whose vectorised sums round differently
// with the allocation's alignment, so its meshes changed with the thread
// count and the process's history (a resumed `ento3d run` gave a different
// mesh); fixed-size sums in a fixed order give the same points every time.
// CGAL's parallel version also needs TBB, which the project does not use.
#include "mesh/internal/cloud_smoothing.h"

#include <omp.h>

#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_types.h>
#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>

#include "core/principal_axes.h"

namespace ento3d::internal {
namespace {

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;

// The height of the quadric h(u, v) = c . (1, u, v, u^2, uv, v^2) fitted by
// least squares to `neighbours` in the frame of their principal axes, at
// the query point's (u, v); false when the fit is degenerate.
bool ProjectOntoJet(const Eigen::Vector3d& query,
                    const std::vector<Eigen::Vector3d>& neighbours,
                    int robust_rounds, double spatial_sigma,
                    Eigen::Vector3d* projected) {
  const PrincipalAxes pca = ComputePrincipalAxes(neighbours);
  const Eigen::Vector3d& centre = pca.centroid;
  const Eigen::Matrix3d& axes = pca.axes;  // columns: n, e1, e2
  // Coordinates scaled by the neighbourhood's extent, for conditioning.
  const double scale = std::sqrt(pca.eigenvalues(2) / neighbours.size());
  if (!(scale > 0.0)) return false;
  auto basis = [&](const Eigen::Vector3d& p, double* h) {
    const Eigen::Vector3d local = axes.transpose() * (p - centre) / scale;
    *h = local(0);
    const double u = local(1), v = local(2);
    Vector6d b;
    b << 1.0, u, v, u * u, u * v, v * v;
    return b;
  };
  const size_t n = neighbours.size();
  std::vector<Vector6d> bases(n);
  std::vector<double> heights(n), prior(n, 1.0), weights(n, 1.0);
  for (size_t i = 0; i < n; ++i) bases[i] = basis(neighbours[i], &heights[i]);
  if (spatial_sigma > 0.0) {
    std::vector<double> squared(n);
    for (size_t i = 0; i < n; ++i)
      squared[i] = (neighbours[i] - query).squaredNorm();
    std::vector<double> sorted = squared;
    std::nth_element(sorted.begin(), sorted.begin() + n / 2, sorted.end());
    const double sigma2 = spatial_sigma * spatial_sigma * sorted[n / 2];
    if (sigma2 > 0.0)
      for (size_t i = 0; i < n; ++i)
        prior[i] = weights[i] = std::exp(-0.5 * squared[i] / sigma2);
  }
  // Tukey's biweight vanishes beyond this many robust sigmas.
  constexpr double kTukeySigmas = 3.0;
  Vector6d coefficients;
  std::vector<double> residuals(n);
  for (int round = 0;; ++round) {
    Matrix6d normal = Matrix6d::Zero();
    Vector6d rhs = Vector6d::Zero();
    for (size_t i = 0; i < n; ++i) {
      normal += weights[i] * bases[i] * bases[i].transpose();
      rhs += weights[i] * heights[i] * bases[i];
    }
    const Eigen::LDLT<Matrix6d> solver(normal);
    if (solver.info() != Eigen::Success || !(solver.rcond() > 1e-12))
      return false;
    coefficients = solver.solve(rhs);
    if (round == robust_rounds) break;
    for (size_t i = 0; i < n; ++i)
      residuals[i] = std::abs(heights[i] - coefficients.dot(bases[i]));
    std::vector<double> sorted = residuals;
    std::nth_element(sorted.begin(), sorted.begin() + n / 2, sorted.end());
    const double cutoff = kTukeySigmas * 1.4826 * sorted[n / 2];
    if (!(cutoff > 0.0)) break;  // an exact fit: nothing to reweight
    for (size_t i = 0; i < n; ++i) {
      const double t = residuals[i] / cutoff;
      weights[i] = t < 1.0 ? prior[i] * (1 - t * t) * (1 - t * t) : 0.0;
    }
  }
  double unused;
  const Vector6d b = basis(query, &unused);
  const Eigen::Vector3d local(coefficients.dot(b), b(1), b(2));
  *projected = centre + axes * local * scale;
  return projected->allFinite();
}

}  // namespace

size_t JetSmoothPoints(int k, int robust_rounds, double spatial_sigma,
                       int threads, std::vector<Eigen::Vector3f>* points) {
  // A degree-2 jet has 6 coefficients.
  constexpr int kMinPoints = 6;
  if (k < kMinPoints || points->size() <= size_t(k)) return 0;
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  cloud->points.reserve(points->size());
  for (const Eigen::Vector3f& p : *points)
    cloud->points.emplace_back(p.x(), p.y(), p.z());
  cloud->width = static_cast<uint32_t>(cloud->points.size());
  cloud->height = 1;
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
  tree.setInputCloud(cloud);
  std::vector<Eigen::Vector3f> smoothed = *points;
  size_t moved = 0;
  const long n = static_cast<long>(points->size());
#pragma omp parallel num_threads(threads > 0 ? threads : omp_get_max_threads())
  {
    std::vector<int> index(k);
    std::vector<float> squared(k);
    std::vector<Eigen::Vector3d> neighbours;
    neighbours.reserve(k);
#pragma omp for schedule(dynamic, 2048) reduction(+ : moved)
    for (long i = 0; i < n; ++i) {
      const int found =
          tree.nearestKSearch(cloud->points[i], k, index, squared);
      if (found < kMinPoints) continue;
      neighbours.clear();
      for (int j = 0; j < found; ++j)
        neighbours.push_back((*points)[index[j]].cast<double>());
      Eigen::Vector3d projected;
      if (!ProjectOntoJet((*points)[i].cast<double>(), neighbours,
                          robust_rounds, spatial_sigma, &projected))
        continue;
      smoothed[i] = projected.cast<float>();
      ++moved;
    }
  }
  *points = std::move(smoothed);
  return moved;
}

}  // namespace ento3d::internal
