// The image pairs worth matching when there is no rig but prior poses (a
// given calibration such as Middlebury's): each image with the k images
// whose viewing directions are closest to its own. On a ring or a dome
// these are the neighbours that see the same side of the object; matching
// only them avoids quadratic matching and false matches across the object.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "core/option_set.h"
#include "core/reconstruction.h"

namespace ento3d {

struct PriorPairOptions {
  // Nearest images (by viewing-direction angle) matched with each image.
  int nearest = 6;
  // Pairs whose viewing directions differ by more than this are not
  // matched even when among the nearest, degrees.
  double max_angle_deg = 90.0;

  bool Check(std::string* error) const;
};

// Its settings, declared once (core/option_set.h): the flags of `ento3d
// refine`, its rig.yaml keys and its ranges.
void DescribeOptions(OptionSet<PriorPairOptions>* set);

// Name pairs of `model`'s images, each once, the lower image id first,
// sorted by ids. Only images named in `names` take part (the database's
// images; all when `names` is empty).
std::vector<std::pair<std::string, std::string>> NearestViewPairs(
    const Reconstruction& model, const std::vector<std::string>& names,
    const PriorPairOptions& options);

}  // namespace ento3d
