#include "daisy_mvs/mvs_view.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Dense>

namespace ento3d {

BoundingSphere SphereFromCameras(const std::vector<MvsView>& views,
                                 double fraction) {
  // Minimise the sum of squared distances to the optical axes:
  // sum (I - d d^T) (x - c) = 0.
  Eigen::Matrix3d a = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  for (const MvsView& view : views) {
    const Eigen::Vector3d d =
        (view.cam_from_world.rotation.conjugate() * Eigen::Vector3d::UnitZ())
            .normalized();
    const Eigen::Matrix3d p = Eigen::Matrix3d::Identity() - d * d.transpose();
    a += p;
    b += p * view.Centre();
  }
  BoundingSphere sphere;
  if (views.empty()) return sphere;
  sphere.centre = a.ldlt().solve(b);
  double mean_distance = 0;
  for (const MvsView& view : views)
    mean_distance += (view.Centre() - sphere.centre).norm();
  sphere.radius = fraction * mean_distance / views.size();
  return sphere;
}

BoundingSphere SphereFromPoints(const std::vector<Eigen::Vector3d>& points,
                                double percentile, double margin) {
  BoundingSphere sphere;
  if (points.empty()) return sphere;
  for (int k = 0; k < 3; ++k) {
    std::vector<double> values;
    for (const auto& p : points) values.push_back(p[k]);
    std::nth_element(values.begin(), values.begin() + values.size() / 2,
                     values.end());
    sphere.centre[k] = values[values.size() / 2];
  }
  std::vector<double> distances;
  for (const auto& p : points) distances.push_back((p - sphere.centre).norm());
  const size_t index =
      std::min(distances.size() - 1,
               static_cast<size_t>(percentile * (distances.size() - 1)));
  std::nth_element(distances.begin(), distances.begin() + index,
                   distances.end());
  sphere.radius = margin * distances[index];
  return sphere;
}

std::vector<int> SelectNeighbours(const std::vector<MvsView>& views,
                                  int reference, const BoundingSphere& sphere,
                                  int count, double min_deg, double max_deg,
                                  double ideal_deg) {
  const MvsView& ref = views[reference];
  const Eigen::Vector3d ref_ray = (ref.Centre() - sphere.centre).normalized();
  struct Candidate {
    int index;
    double angle_deg;
    Eigen::Vector2d direction;  // baseline direction in the reference image
  };
  std::vector<Candidate> candidates;
  for (int j = 0; j < static_cast<int>(views.size()); ++j) {
    if (j == reference) continue;
    const Eigen::Vector3d ray =
        (views[j].Centre() - sphere.centre).normalized();
    const double angle =
        std::acos(std::clamp(ref_ray.dot(ray), -1.0, 1.0)) * 180.0 / M_PI;
    if (angle < min_deg || angle > max_deg) continue;
    const Eigen::Vector3d baseline_in_cam =
        ref.cam_from_world.rotation * (views[j].Centre() - ref.Centre());
    Eigen::Vector2d direction = baseline_in_cam.head<2>();
    if (direction.norm() > 0) direction.normalize();
    candidates.push_back({j, angle, direction});
  }
  std::vector<int> chosen;
  std::vector<Eigen::Vector2d> chosen_directions;
  while (static_cast<int>(chosen.size()) < count && !candidates.empty()) {
    // Greedy: closeness to the ideal angle plus a penalty for baselines in
    // a direction already covered.
    size_t best = 0;
    double best_cost = 1e300;
    for (size_t c = 0; c < candidates.size(); ++c) {
      double cost = std::abs(candidates[c].angle_deg - ideal_deg) / ideal_deg;
      for (const Eigen::Vector2d& d : chosen_directions) {
        cost += std::max(0.0, candidates[c].direction.dot(d));
      }
      if (cost < best_cost) {
        best_cost = cost;
        best = c;
      }
    }
    chosen.push_back(candidates[best].index);
    chosen_directions.push_back(candidates[best].direction);
    candidates.erase(candidates.begin() + best);
  }
  return chosen;
}

}  // namespace ento3d
