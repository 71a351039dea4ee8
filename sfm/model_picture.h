// A picture of a sparse model for a person to check an SfM result at a
// glance: its points in their colours and its cameras (red, with a short
// line along the viewing direction), seen orthographically from above and
// from the side. "Above" looks down the normal of the plane the cameras
// lie nearest (a ring around an object, a drone's flight), or of the
// points' plane when the cameras do not span one; up is where the cameras'
// images have theirs, or (cameras looking straight down) where the
// cameras are.
#pragma once

#include <string>

#include <opencv2/core.hpp>

#include "core/reconstruction.h"

namespace ento3d {

struct ModelPictureOptions {
  // Side of each of the two square panels, pixels.
  int panel_px = 600;
  // The view is framed on the points between these quantiles of each
  // coordinate (and all cameras), so a few stray points do not shrink it.
  double frame_quantile = 0.01;
  // Radius of a point's dot, pixels (0: one pixel).
  int point_radius_px = 1;
  // Length of a camera's direction line, as a fraction of the panel.
  double camera_line_fraction = 0.04;

  bool Check(std::string* error) const;
};

// A CV_8UC3 picture of two panels side by side ("top", "side"), titled with
// the model's image and point counts and `title`. Throws OptionError for
// bad options, Error for a model without images or points.
cv::Mat RenderModelPicture(const Reconstruction& model,
                           const std::string& title,
                           const ModelPictureOptions& options = {});

}  // namespace ento3d
