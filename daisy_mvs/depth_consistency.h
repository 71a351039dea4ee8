// Cross-view consistency of depth maps (beyond the paper's per-pair test):
// a depth of one view is kept only when the depth maps of enough other views
// agree with it where its point projects, which removes the silhouette
// fattening and the repeated-texture matches that a single reference's
// pairs agree on by chance. Agreeing depths are averaged, in the reference
// view's depth, which also lowers the noise.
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

// `candidates[i]` lists the views whose depth maps are checked for view i
// (its neighbours). Uses options.cross_view_*. Depth (and confidence) maps
// are filtered in place; empty ones are skipped. All views are tested
// against the unfiltered maps.
CrossViewConsistencyStats FilterByCrossViewConsistency(
    const std::vector<MvsView>& views,
    const std::vector<std::vector<int>>& candidates,
    const DaisyMvsOptions& options, std::vector<ViewDepth>* depths);

}  // namespace ento3d
