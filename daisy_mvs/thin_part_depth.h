// Depths of parts thinner than the matching windows (legs, antennae). A
// DAISY window wider than a leg sees mostly the leg's silhouette, and a
// silhouette moves with the part's axis, not with its surface: the matched
// depth lies on the axis, up to the part's radius behind the surface that
// the pixel sees, and the photometric refinement cannot move it (too few
// window pixels away from the silhouette). Modelled as a round tube whose
// radius is the mask's local half-width, the surface a pixel sees lies
// sqrt(R^2 - x^2) pixel footprints in front of the axis, x being the pixel's
// distance from the part's centre line.
#pragma once

#include <opencv2/core.hpp>

#include "daisy_mvs/mvs_view.h"
#include "daisy_mvs/view_depth.h"

namespace ento3d {

struct ThinPartStats {
  long corrected = 0;  // depths moved to the tube's surface
};

// For each sample of `view_depth` (the strided map of `view`) with a depth
// whose pixel lies on a part of `view.mask` at most `max_half_width_px`
// pixels wide on either side of its centre line, how many pixel footprints
// the modelled tube's surface lies in front of the part's axis; -1 at every
// other sample (CV_32F, the depth map's size). Empty when max_half_width_px
// <= 0 or the view has no mask.
cv::Mat TubeOffsetsPx(const MvsView& view, double max_half_width_px,
                      const ViewDepth& view_depth);

// The thin-part samples of TubeOffsetsPx: CV_8U, 255 on them; empty when
// `tube_offsets_px` is. The photometric refinement leaves these to the tube
// model: its windows there hold mostly silhouette pixels, and refining them
// leaves the legs' depths behind the surface (docs/tuning.md:
// DaisyMvsOptions::thin_part_max_half_width).
cv::Mat ThinPartSamples(const cv::Mat& tube_offsets_px);

// Moves each depth of `view_depth` with an offset in `tube_offsets_px`
// (TubeOffsetsPx of the same map) to the modelled tube surface. Does
// nothing when `tube_offsets_px` is empty.
ThinPartStats MoveThinPartDepthsToTheSurface(const MvsView& view,
                                             const cv::Mat& tube_offsets_px,
                                             ViewDepth* view_depth);

}  // namespace ento3d
