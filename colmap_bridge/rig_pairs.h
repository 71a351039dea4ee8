// The image pairs worth matching on a turntable rig: each view with its
// neighbours in pan (same tilt) and with the nearest pans of the adjacent
// tilts, as a list for `colmap matches_importer --match_type pairs`.
// Matching only these avoids the quadratic exhaustive matching and the
// false matches between views that see opposite sides of the specimen.
#pragma once

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "core/option_set.h"
#include "core/rig_model.h"

namespace ento3d {

struct RigPairOptions {
  // Pan neighbours on each side at the same tilt (1 = only the next pan).
  int pan_neighbours = 2;
  // Pan neighbours on each side at the adjacent tilts (0 = only the view at
  // the same pan).
  int cross_tilt_pan_neighbours = 1;
  // How many tilt rows up and down are matched.
  int tilt_neighbours = 1;
  // Match every pair instead (small sets, or rigs of unknown order).
  bool exhaustive = false;

  bool Check(std::string* error) const;
};

// Its settings, declared once (core/option_set.h): the flags of `ento3d
// refine`, its rig.yaml keys and its ranges.
void DescribeOptions(OptionSet<RigPairOptions>* set);

// Name pairs, each once with the lower view index first, in view order.
// `names[i]` is the image name of `views[i]`; views not in `views` are
// simply absent (their pairs are dropped). Pans wrap around when the plan
// covers the full circle.
std::vector<std::pair<std::string, std::string>> RigNeighbourPairs(
    const RigAcquisition& acquisition, const std::vector<RigView>& views,
    const std::vector<std::string>& names, const RigPairOptions& options);

// "name1 name2" per line, written atomically.
void WritePairList(
    const std::filesystem::path& path,
    const std::vector<std::pair<std::string, std::string>>& pairs);

}  // namespace ento3d
