// Colour per vertex: from the photographs (the best-facing views in which
// the vertex is visible, blended), or from the cloud's colours.
#pragma once

#include <map>
#include <string>

#include <opencv2/core.hpp>

#include "core/option_set.h"
#include "core/point_cloud.h"
#include "core/reconstruction.h"

namespace ento3d {

struct VertexColourOptions {
  // Views blended per vertex (the best-facing ones that see it).
  int max_views = 3;
  // Views whose direction to the vertex is more than this from the vertex
  // normal are not used (degrees; grazing views smear colour).
  double max_angle_deg = 75.0;
  // A vertex is occluded in a view when its depth exceeds the rasterised
  // depth there by more than this fraction of the depth.
  double depth_tolerance = 0.005;
  // Depth buffers are rasterised at most this many pixels on the long side
  // (the projection is scaled); occlusion does not need full resolution.
  int max_depth_buffer_side = 1600;

  bool Check(std::string* error) const;
};

// Its fields, declared once (core/option_set.h): the colour flags of `ento3d
// mesh` (colour-...) and their ranges.
void DescribeOptions(OptionSet<VertexColourOptions>* set);

struct VertexColourSummary {
  std::string source;  // "views", "cloud" or "none"
  size_t views_used = 0;
  size_t coloured_vertices = 0;
  size_t uncoloured_vertices = 0;  // seen by no view; nearest coloured copied
  double seconds = 0.0;
  std::string Report() const;
};

// Colours `mesh` from images keyed by image id (BGR, 8-bit, the size of the
// image's camera). Throws Error when an image's size differs from its
// camera's or an image id is not in the reconstruction.
void ColourFromViews(const Reconstruction& reconstruction,
                     const std::map<image_t, cv::Mat>& images,
                     const VertexColourOptions& options, TriangleMesh* mesh,
                     VertexColourSummary* summary);

// Colours each vertex with the colour of the nearest cloud point. Throws
// Error when the cloud has no colours.
void ColourFromCloud(const PointCloud& cloud, TriangleMesh* mesh,
                     VertexColourSummary* summary);

}  // namespace ento3d
