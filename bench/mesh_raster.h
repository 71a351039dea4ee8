// A small software rasteriser for the benchmarks' pictures: orthographic
// views of triangle meshes with Lambert shading and a z-buffer, so a
// reconstructed mesh can be shown beside the true one without a GPU or a
// viewer. Not part of any module's API.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "core/point_cloud.h"

namespace ento3d::bench {

struct RasterCamera {
  Eigen::Vector3f centre = Eigen::Vector3f::Zero();  // looked at, mm
  float radius_mm = 1.0f;       // half the picture's width, mm
  double azimuth_deg = -60.0;   // about world z, from +x
  double elevation_deg = 25.0;  // above the x-y plane
  int size_px = 480;            // square picture
};

// Grey Lambert shading (two-sided: open meshes show their back faces
// darker), white background. BGR, 8 bits.
cv::Mat RenderLambert(const TriangleMesh& mesh, const RasterCamera& camera);

// One column per mesh, one row per view (camera with each azimuth and
// elevation in `views`), a title above each column.
cv::Mat RenderComparison(const std::vector<std::string>& titles,
                         const std::vector<const TriangleMesh*>& meshes,
                         RasterCamera camera,
                         const std::vector<Eigen::Vector2d>& views);

}  // namespace ento3d::bench
