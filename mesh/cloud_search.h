// Nearest-neighbour queries on a point cloud (a PCL k-d tree), for trimming
// surfaces far from the points and for colouring vertices from the cloud.
#pragma once

#include <memory>
#include <vector>

#include <Eigen/Core>

namespace ento3d {

class CloudSearch {
 public:
  // Throws Error when `points` is empty.
  explicit CloudSearch(const std::vector<Eigen::Vector3f>& points);
  ~CloudSearch();
  CloudSearch(const CloudSearch&) = delete;
  CloudSearch& operator=(const CloudSearch&) = delete;

  // Index of the nearest point and the distance to it, for each query
  // (OpenMP over queries).
  void Nearest(const std::vector<Eigen::Vector3f>& queries,
               std::vector<int>* indices, std::vector<float>* distances) const;
  // The k nearest points of one query (fewer when the cloud is small).
  std::vector<int> KNearest(const Eigen::Vector3f& query, int k) const;
  // The cloud's spacing: the mean distance of a point to its k nearest
  // neighbours, averaged over at most `max_samples` points.
  double AverageSpacing(int k, size_t max_samples = 20000) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ento3d
