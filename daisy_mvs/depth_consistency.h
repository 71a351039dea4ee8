// Cross-view consistency of depth maps (beyond the paper's per-pair test):
// each depth of a view is compared with the depth maps of other views where
// its point projects (interpolated between their pixels on one surface).
// The agreeing depths are averaged (their median, in the reference view's
// depth): each view's map is matched from only a few pairs, and the average
// over a few dozen views is what lowers the noise. Optionally a depth without
// enough agreeing views is removed, which also removes silhouette fattening and
// the repeated-texture matches that a single reference's pairs agree on by
// chance.
#pragma once

#include <vector>

#include "daisy_mvs/mvs_options.h"
#include "daisy_mvs/mvs_view.h"
#include "daisy_mvs/view_depth.h"

namespace ento3d {

struct CrossViewConsistencyStats {
  long tested = 0;   // depths tested
  long removed = 0;  // depths without enough confirming views
};

// `candidates[i]` lists the views whose depth maps are checked for view i.
// Uses options.cross_view_*: nothing is done when cross_view_min_views is 0
// and cross_view_average is off. Depth (and confidence) maps are averaged
// and filtered in place; empty ones are skipped. All views are compared
// with the maps as they were before the call.
CrossViewConsistencyStats FilterByCrossViewConsistency(
    const std::vector<MvsView>& views,
    const std::vector<std::vector<int>>& candidates,
    const DaisyMvsOptions& options, std::vector<ViewDepth>* depths);

}  // namespace ento3d
