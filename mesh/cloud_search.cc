#include "mesh/cloud_search.h"

#include <algorithm>
#include <cmath>

#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_types.h>

#include "core/error.h"

namespace ento3d {

struct CloudSearch::Impl {
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud{new pcl::PointCloud<pcl::PointXYZ>};
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
};

CloudSearch::CloudSearch(const std::vector<Eigen::Vector3f>& points)
    : impl_(std::make_unique<Impl>()) {
  Require(!points.empty(), "nearest-neighbour search on an empty cloud");
  impl_->cloud->points.resize(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    impl_->cloud->points[i].getVector3fMap() = points[i];
  }
  impl_->cloud->width = static_cast<uint32_t>(points.size());
  impl_->cloud->height = 1;
  impl_->tree.setInputCloud(impl_->cloud);
}

CloudSearch::~CloudSearch() = default;

void CloudSearch::Nearest(const std::vector<Eigen::Vector3f>& queries,
                          std::vector<int>* indices,
                          std::vector<float>* distances) const {
  indices->assign(queries.size(), -1);
  distances->assign(queries.size(), 0.0f);
#pragma omp parallel
  {
    std::vector<int> index(1);
    std::vector<float> squared(1);
#pragma omp for schedule(dynamic, 1024)
    for (long i = 0; i < static_cast<long>(queries.size()); ++i) {
      pcl::PointXYZ query;
      query.getVector3fMap() = queries[i];
      if (impl_->tree.nearestKSearch(query, 1, index, squared) > 0) {
        (*indices)[i] = index[0];
        (*distances)[i] = std::sqrt(squared[0]);
      } else {
        (*distances)[i] = std::numeric_limits<float>::infinity();
      }
    }
  }
}

std::vector<int> CloudSearch::KNearest(const Eigen::Vector3f& query,
                                       int k) const {
  std::vector<int> index;
  std::vector<float> squared;
  pcl::PointXYZ point;
  point.getVector3fMap() = query;
  impl_->tree.nearestKSearch(point, k, index, squared);
  return index;
}

double CloudSearch::AverageSpacing(int k, size_t max_samples) const {
  const size_t n = impl_->cloud->size();
  if (n < 2) return 0.0;
  const int neighbours = std::min<int>(k + 1, static_cast<int>(n));
  const size_t step = std::max<size_t>(1, n / std::max<size_t>(1, max_samples));
  // Per-sample means summed in index order afterwards: a reduction's order
  // depends on the thread count, and its last bits moved the advancing
  // front's edge bound, so meshes changed with the number of threads.
  const long samples = static_cast<long>((n + step - 1) / step);
  std::vector<double> means(samples, -1.0);
#pragma omp parallel
  {
    std::vector<int> index;
    std::vector<float> squared;
#pragma omp for
    for (long s = 0; s < samples; ++s) {
      // The first neighbour is the point itself; average over the others,
      // as CGAL's compute_average_spacing does.
      if (impl_->tree.nearestKSearch(impl_->cloud->points[s * step], neighbours,
                                     index, squared) < 2)
        continue;
      double mean = 0.0;
      for (size_t j = 1; j < squared.size(); ++j) mean += std::sqrt(squared[j]);
      means[s] = mean / double(squared.size() - 1);
    }
  }
  double sum = 0.0;
  size_t count = 0;
  for (const double mean : means) {
    if (mean < 0.0) continue;
    sum += mean;
    ++count;
  }
  return count > 0 ? sum / double(count) : 0.0;
}

}  // namespace ento3d
