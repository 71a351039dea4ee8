// Cloud clean-up with PCL filters and OpenMP normal estimation.
#include "mesh/cloud_cleanup.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <vector>

#include <omp.h>
#include <pcl/features/normal_3d_omp.h>
#include <pcl/filters/radius_outlier_removal.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/pcl_config.h>
#include <pcl/point_types.h>

#include "core/error.h"
#include "core/progress.h"
#include "mesh/internal/cloud_smoothing.h"
#include "mesh/normal_orientation.h"

namespace ento3d {
namespace {

using PclPoint = pcl::PointXYZRGBNormal;
using PclCloud = pcl::PointCloud<PclPoint>;

constexpr size_t kMinPoints = 10;

PclCloud::Ptr ToPcl(const PointCloud& cloud, size_t* invalid) {
  PclCloud::Ptr out(new PclCloud);
  out->points.reserve(cloud.size());
  *invalid = 0;
  for (size_t i = 0; i < cloud.size(); ++i) {
    if (!cloud.points[i].allFinite()) {
      ++*invalid;
      continue;
    }
    PclPoint p;
    p.getVector3fMap() = cloud.points[i];
    if (cloud.HasNormals() && cloud.normals[i].allFinite()) {
      p.getNormalVector3fMap() = cloud.normals[i];
    } else {
      p.getNormalVector3fMap().setZero();
    }
    if (cloud.HasColors()) {
      p.r = cloud.colors[i][0];
      p.g = cloud.colors[i][1];
      p.b = cloud.colors[i][2];
    } else {
      p.r = p.g = p.b = 0;
    }
    p.a = 255;
    out->points.push_back(p);
  }
  out->width = static_cast<uint32_t>(out->points.size());
  out->height = 1;
  out->is_dense = true;
  return out;
}

PointCloud FromPcl(const PclCloud& cloud, bool colors) {
  PointCloud out;
  out.points.reserve(cloud.size());
  out.normals.reserve(cloud.size());
  for (const PclPoint& p : cloud.points) {
    out.points.push_back(p.getVector3fMap());
    out.normals.push_back(p.getNormalVector3fMap());
    if (colors) out.colors.emplace_back(p.r, p.g, p.b);
  }
  return out;
}

template <typename Filter>
PclCloud::Ptr Apply(Filter* filter, const PclCloud::Ptr& input) {
  PclCloud::Ptr output(new PclCloud);
  filter->setInputCloud(input);
  filter->filter(*output);
  return output;
}

// Statistical outlier removal as PCL's (mean distance to the k nearest
// neighbours above mean + std_ratio * sigma over the cloud), except that a
// rejected point whose mean distance is close to its neighbours' is kept
// (CloudCleanupOptions::statistical_local_ratio).
PclCloud::Ptr RemoveStatisticalOutliers(const PclCloud::Ptr& cloud,
                                        const CloudCleanupOptions& options) {
  const int k = options.statistical_k;
  pcl::KdTreeFLANN<PclPoint> tree;
  tree.setInputCloud(cloud);
  const long n = static_cast<long>(cloud->size());
  std::vector<float> mean(n, 0.0f);
#pragma omp parallel for schedule(dynamic, 4096) num_threads( \
    options.num_threads > 0 ? options.num_threads : omp_get_max_threads())
  for (long i = 0; i < n; ++i) {
    std::vector<int> index(k + 1);
    std::vector<float> squared(k + 1);
    const int found =
        tree.nearestKSearch(cloud->points[i], k + 1, index, squared);
    double sum = 0.0;
    for (int j = 1; j < found; ++j) sum += std::sqrt(squared[j]);
    mean[i] = found > 1 ? static_cast<float>(sum / (found - 1)) : 0.0f;
  }
  double sum = 0.0, sum2 = 0.0;
  for (float d : mean) {
    sum += d;
    sum2 += double(d) * d;
  }
  const double mu = sum / n;
  const double sigma = std::sqrt(std::max(0.0, sum2 / n - mu * mu));
  const double threshold = mu + options.statistical_std_ratio * sigma;
  PclCloud::Ptr out(new PclCloud);
  out->points.reserve(cloud->size());
  // The few rejected points are queried again rather than every point's
  // neighbours kept (k ints per point: 128 MB for 2 million at k = 16).
  std::vector<float> around;
  std::vector<int> index(k + 1);
  std::vector<float> squared(k + 1);
  for (long i = 0; i < n; ++i) {
    bool keep = mean[i] <= threshold;
    const int found =
        keep || options.statistical_local_ratio <= 0.0
            ? 0
            : tree.nearestKSearch(cloud->points[i], k + 1, index, squared);
    if (found > 1) {
      around.clear();
      for (int j = 1; j < found; ++j) around.push_back(mean[index[j]]);
      std::nth_element(around.begin(), around.begin() + around.size() / 2,
                       around.end());
      keep = mean[i] <=
             options.statistical_local_ratio * around[around.size() / 2];
    }
    if (keep) out->points.push_back(cloud->points[i]);
  }
  out->width = static_cast<uint32_t>(out->points.size());
  out->height = 1;
  out->is_dense = true;
  return out;
}

// Normals from PCA of the k nearest neighbours (PCL, OpenMP). Points
// without a valid normal (too few neighbours) are dropped.
PclCloud::Ptr EstimateNormals(const PclCloud::Ptr& cloud, int k, int threads) {
  pcl::PointCloud<pcl::PointXYZ>::Ptr xyz(new pcl::PointCloud<pcl::PointXYZ>);
  pcl::copyPointCloud(*cloud, *xyz);
  pcl::NormalEstimationOMP<pcl::PointXYZ, pcl::Normal> estimation;
  estimation.setNumberOfThreads(threads);
  estimation.setInputCloud(xyz);
  estimation.setKSearch(k);
  pcl::PointCloud<pcl::Normal> normals;
  estimation.compute(normals);
  PclCloud::Ptr out(new PclCloud);
  out->points.reserve(cloud->size());
  for (size_t i = 0; i < cloud->size(); ++i) {
    const Eigen::Vector3f n = normals.points[i].getNormalVector3fMap();
    if (!n.allFinite() || n.squaredNorm() < 0.5f) continue;
    PclPoint p = cloud->points[i];
    p.getNormalVector3fMap() = n;
    out->points.push_back(p);
  }
  out->width = static_cast<uint32_t>(out->points.size());
  out->height = 1;
  return out;
}

void OrientTowardCameras(const std::vector<Eigen::Vector3d>& centres,
                         PointCloud* cloud) {
#pragma omp parallel for
  for (long i = 0; i < static_cast<long>(cloud->size()); ++i) {
    const Eigen::Vector3d p = cloud->points[i].cast<double>();
    double best = std::numeric_limits<double>::infinity();
    Eigen::Vector3d toward = Eigen::Vector3d::UnitZ();
    for (const Eigen::Vector3d& c : centres) {
      const double d = (c - p).squaredNorm();
      if (d < best) {
        best = d;
        toward = c - p;
      }
    }
    if (cloud->normals[i].cast<double>().dot(toward) < 0.0)
      cloud->normals[i] = -cloud->normals[i];
  }
}

}  // namespace

std::string internal::PclVersion() { return PCL_VERSION_PRETTY; }

void DescribeOptions(OptionSet<CloudCleanupOptions>* set) {
  using O = CloudCleanupOptions;
  set->Add("voxel", &O::voxel_size_mm,
           "Voxel size in mm for down-sampling (0: none)")
      .AtLeast(0);
  set->Add("outlier-k", &O::statistical_k,
           "Neighbours of the statistical outlier removal (0: off)")
      .AtLeast(0);
  set->Add("outlier-std", &O::statistical_std_ratio,
           "Standard deviations beyond which a point is an outlier")
      .Above(0);
  set->Add("outlier-local", &O::statistical_local_ratio,
           "Keep a rejected point whose mean neighbour distance is at most "
           "this multiple of its neighbours' (sparse but regular surface; 0: "
           "the global test alone)")
      .AtLeast(0);
  set->Add("radius", &O::radius_mm,
           "Radius outlier removal: radius in mm (0: off)")
      .AtLeast(0);
  set->Add("radius-neighbours", &O::radius_min_neighbours,
           "Radius outlier removal: neighbours needed within the radius")
      .AtLeast(1);
  set->Add("smooth-k", &O::smooth_k,
           "Jet smoothing: move each point onto the quadric through this "
           "many neighbours before meshing (0: off; else at least 6)")
      .AtLeast(0);
  set->Add("smooth-robust", &O::smooth_robust_rounds,
           "Jet smoothing: robust refits that ignore points off the surface "
           "(0: plain least squares)")
      .AtLeast(0);
  set->Add("smooth-spatial-sigma", &O::smooth_spatial_sigma,
           "Jet smoothing: Gaussian weight of the neighbours, sigma in "
           "median neighbour distances (0: all alike)")
      .AtLeast(0);
  set->Add("normal-k", &O::normal_k,
           "Neighbours used to estimate normals where the cloud has none")
      .AtLeast(3);
  set->Add("recompute-normals", &O::recompute_normals,
           "Estimate normals even when the cloud has them");
  set->Add("orientation-k", &O::orientation_k,
           "Neighbours of the minimum-spanning-tree normal orientation "
           "(without camera centres)")
      .AtLeast(2);
  set->Add("num-threads", &O::num_threads,
           "Threads of the clean-up's OpenMP steps (0: all)")
      .AtLeast(0);
}

bool CloudCleanupOptions::Check(std::string* error) const {
  if (!CheckDeclaredRanges(*this, error)) return false;
  if (smooth_k != 0 && smooth_k < 6) {
    *error = StrCat("smooth-k = ", smooth_k,
                    ": must be 0 (off) or >= 6 (a quadric's coefficients)");
    return false;
  }
  return true;
}

std::string CloudCleanupSummary::Report() const {
  return StrCat("clean-up: ", input_points, " points -> ", output_points, " (",
                removed_invalid, " non-finite, ", removed_statistical,
                " statistical and ", removed_radius,
                " radius outliers removed, voxel -> ", after_voxel, ", ",
                unoriented_points, " without a usable normal); normals ",
                normals_estimated ? "estimated" : "from input",
                ", oriented by ", orientation,
                smooth_k_used > 0
                    ? StrCat("; ", smoothed_points, " jet-smoothed over ",
                             smooth_k_used, " neighbours")
                    : std::string(),
                " (", FormatDuration(seconds), ")");
}

PointCloud CleanCloud(const PointCloud& cloud,
                      const CloudCleanupOptions& options,
                      const std::vector<Eigen::Vector3d>& camera_centres,
                      CloudCleanupSummary* summary, const std::string& source) {
  const auto start = std::chrono::steady_clock::now();
  std::string error;
  Require<OptionError>(options.Check(&error), error);
  Require(!cloud.empty(), source,
          ": is empty; densify first (ento3d densify) or check the file");
  Require(cloud.IsConsistent(), source,
          ": normals, colours or labels do not have one entry per point");
  CloudCleanupSummary s;
  s.input_points = cloud.size();
  PclCloud::Ptr pcl_cloud = ToPcl(cloud, &s.removed_invalid);
  Require(pcl_cloud->size() >= kMinPoints, source, ": has ", pcl_cloud->size(),
          " points with finite coordinates (", s.removed_invalid,
          " NaN/infinite removed); at least ", kMinPoints, " are needed");
  if (options.statistical_k > 0 &&
      pcl_cloud->size() > size_t(options.statistical_k)) {
    const size_t before = pcl_cloud->size();
    pcl_cloud = RemoveStatisticalOutliers(pcl_cloud, options);
    s.removed_statistical = before - pcl_cloud->size();
  }
  if (options.radius_mm > 0.0) {
    pcl::RadiusOutlierRemoval<PclPoint> ror;
    ror.setRadiusSearch(options.radius_mm);
    ror.setMinNeighborsInRadius(options.radius_min_neighbours);
    const size_t before = pcl_cloud->size();
    pcl_cloud = Apply(&ror, pcl_cloud);
    s.removed_radius = before - pcl_cloud->size();
  }
  // Outliers go first: after down-sampling, every isolated outlier keeps
  // its own voxel while the surface shrinks to one point per voxel, so 1% of
  // outliers in a dense cloud become a third of the points.
  if (options.voxel_size_mm > 0.0) {
    pcl::VoxelGrid<PclPoint> voxel;
    const float leaf = static_cast<float>(options.voxel_size_mm);
    voxel.setLeafSize(leaf, leaf, leaf);
    pcl_cloud = Apply(&voxel, pcl_cloud);
  }
  s.after_voxel = pcl_cloud->size();
  Require(pcl_cloud->size() >= kMinPoints, source, ": only ", pcl_cloud->size(),
          " points are left after outlier removal; loosen the clean-up "
          "options (statistical_std_ratio, radius_mm)");
  s.normals_estimated = !cloud.HasNormals() || options.recompute_normals;
  if (s.normals_estimated) {
    pcl_cloud =
        EstimateNormals(pcl_cloud, options.normal_k, options.num_threads);
  }
  PointCloud out = FromPcl(*pcl_cloud, cloud.HasColors());
  if (s.normals_estimated) {
    if (!camera_centres.empty()) {
      OrientTowardCameras(camera_centres, &out);
      s.orientation = "cameras";
    } else {
      s.unoriented_points = OrientNormalsMst(&out, options.orientation_k);
      s.orientation = "mst";
    }
  } else {
    // Averaging in voxels shortens normals; points whose normals cancel
    // carry no direction and are dropped.
    PointCloud kept;
    for (size_t i = 0; i < out.size(); ++i) {
      const float length = out.normals[i].norm();
      if (!(length > 1e-3f)) continue;
      kept.points.push_back(out.points[i]);
      kept.normals.push_back(out.normals[i] / length);
      if (out.HasColors()) kept.colors.push_back(out.colors[i]);
    }
    s.unoriented_points = out.size() - kept.size();
    out = std::move(kept);
    s.orientation = "input";
  }
  Require(out.size() >= kMinPoints, source, ": only ", out.size(),
          " points have a usable normal; the cloud is too sparse for k = ",
          options.normal_k, " neighbours");
  s.smooth_k_used = options.smooth_k;
  if (options.smooth_k > 0)
    s.smoothed_points = internal::JetSmoothPoints(
        options.smooth_k, options.smooth_robust_rounds,
        options.smooth_spatial_sigma, options.num_threads, &out.points);
  s.output_points = out.size();
  s.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
          .count();
  if (summary) *summary = s;
  return out;
}

}  // namespace ento3d
