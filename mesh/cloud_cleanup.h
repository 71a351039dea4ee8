// Clean-up of a fused cloud before meshing (PCL): statistical and radius
// outlier removal, voxel down-sampling, normals where the cloud has none,
// and a consistent orientation of the normals.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/option_set.h"
#include "core/point_cloud.h"

namespace ento3d {

struct CloudCleanupOptions {
  // Voxel edge in mm for down-sampling (points in a voxel are averaged);
  // 0 keeps every point.
  double voxel_size_mm = 0.0;
  // Statistical outlier removal: a point whose mean distance to its k
  // nearest neighbours exceeds mean + std_ratio * sigma over the cloud is
  // removed. k = 0 disables it.
  int statistical_k = 16;
  double statistical_std_ratio = 2.0;
  // A point that test rejects is kept when its mean distance is at most this
  // multiple of the median of its k neighbours' mean distances: a surface
  // seen at grazing angles or half occluded (the waist under the wings) is
  // sparse but regular, an outlier is far apart from its neighbours. 0 keeps
  // the global test alone (docs/tuning.md:
  // CloudCleanupOptions::statistical_local_ratio).
  double statistical_local_ratio = 2.0;
  // Radius outlier removal: points with fewer than radius_min_neighbours
  // others within radius_mm are removed. radius_mm = 0 disables it.
  double radius_mm = 0.0;
  int radius_min_neighbours = 4;
  // Jet smoothing (the last step): each point moves onto the quadric fitted
  // to its smooth_k nearest neighbours, averaging depth noise away before
  // the surface interpolates the points. 0 disables it; 256 starts to
  // flatten the legs (docs/tuning.md: CloudCleanupOptions::smooth_k).
  int smooth_k = 128;
  // Robust refits of each jet (Tukey's biweight of the residuals; 0: plain
  // least squares). DAISY leaves a tail of points a few pixels inside the
  // surface, which the plain fit follows (docs/tuning.md:
  // CloudCleanupOptions::smooth_robust_rounds).
  int smooth_robust_rounds = 2;
  // Gaussian weights of the neighbours by distance, sigma = this x the
  // median neighbour distance (0: all alike). Off: it keeps legs round but
  // roughens the mesh (docs/tuning.md:
  // CloudCleanupOptions::smooth_spatial_sigma).
  double smooth_spatial_sigma = 0.0;
  // Neighbours used to estimate normals where the cloud has none.
  int normal_k = 16;
  // Re-estimate normals even when the cloud has them.
  bool recompute_normals = false;
  // Neighbours of the minimum-spanning-tree orientation (used when no camera
  // centres are given).
  int orientation_k = 12;
  // Threads for the OpenMP steps; 0 uses all.
  int num_threads = 0;

  bool Check(std::string* error) const;
};

// Its fields, declared once (core/option_set.h): the clean-up flags of `ento3d
// mesh` and their ranges.
void DescribeOptions(OptionSet<CloudCleanupOptions>* set);

struct CloudCleanupSummary {
  size_t input_points = 0;
  size_t removed_invalid = 0;  // NaN / infinite coordinates
  size_t removed_statistical = 0;
  size_t removed_radius = 0;
  size_t after_voxel = 0;
  size_t output_points = 0;
  bool normals_estimated = false;
  std::string orientation;       // "input", "cameras" or "mst"
  size_t unoriented_points = 0;  // MST could not reach them; removed
  int smooth_k_used = 0;
  size_t smoothed_points = 0;  // moved by jet smoothing
  double seconds = 0.0;
  std::string Report() const;
};

// Returns the cleaned cloud. `camera_centres` (world, mm) orient estimated
// normals toward the nearest centre; when empty, CGAL's MST orientation is
// used. Throws Error naming `source` for an empty cloud, fewer than 10
// valid points, inconsistent attributes, or bad options.
PointCloud CleanCloud(const PointCloud& cloud,
                      const CloudCleanupOptions& options,
                      const std::vector<Eigen::Vector3d>& camera_centres,
                      CloudCleanupSummary* summary,
                      const std::string& source = "the point cloud");

namespace internal {
std::string PclVersion();  // e.g. "1.13.0"
}  // namespace internal

}  // namespace ento3d
