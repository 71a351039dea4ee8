// Photometric refinement of a view's depths along their rays. DAISY's wide
// windows find the right depth robustly but not precisely: on the curved,
// camera-lit surfaces of a specimen a 8-15 px window's best match lies
// behind the surface (its window sags over a convex surface, and the
// shading that moves with the lamp pulls it toward the object's axis). A
// small window compared by normalised cross-correlation, which ignores local
// gain and offset, fixes the depth within a few ground pixels of DAISY's.
#pragma once

#include <vector>

#include "daisy_mvs/mvs_options.h"
#include "daisy_mvs/mvs_view.h"
#include "daisy_mvs/view_depth.h"

namespace ento3d {

struct PhotometricRefinementStats {
  long depths = 0;       // depths tried
  long refined = 0;      // moved to an interior cost minimum
  long skipped = 0;      // marked in `skip`: kept as matched
  long untextured = 0;   // window too flat to correlate: kept as matched
  long unsupported = 0;  // fewer than two neighbours saw the window: kept
  long at_bound = 0;     // the minimum lay at the search bound: kept
};

// Moves each depth of `view_depth` (the reference view `ref`'s strided map)
// to the minimum over depths within options.ncc_search_ground_px of it of the
// mean (1 - NCC) between the reference's window (fronto-parallel, radius
// options.ncc_window_radius at full resolution) and its projections into
// `neighbours`, with a parabola through the minimum. Depths whose minimum is
// not interior are kept unchanged, and so are those where `skip` (CV_8U,
// the depth map's size; may be empty) is non-zero. Does nothing when the
// radius is 0.
PhotometricRefinementStats RefineDepthsPhotometrically(
    const MvsView& ref, const std::vector<const MvsView*>& neighbours,
    const DaisyMvsOptions& options, const cv::Mat& skip, ViewDepth* view_depth);

}  // namespace ento3d
