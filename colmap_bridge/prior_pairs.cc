#include "colmap_bridge/prior_pairs.h"

#include <algorithm>
#include <cmath>
#include <set>

#include "core/error.h"

namespace ento3d {

void DescribeOptions(OptionSet<PriorPairOptions>* set) {
  using O = PriorPairOptions;
  set->Add("nearest-views", &O::nearest,
           "Without a rig: images matched with each image (nearest prior "
           "viewing directions)")
      .AtLeast(1);
  set->Add("max-angle-deg", &O::max_angle_deg,
           "Without a rig: largest angle between two images' viewing "
           "directions for them to be matched, degrees")
      .Above(0)
      .AtMost(180);
}

bool PriorPairOptions::Check(std::string* error) const {
  return CheckDeclaredRanges(*this, error);
}

std::vector<std::pair<std::string, std::string>> NearestViewPairs(
    const Reconstruction& model, const std::vector<std::string>& names,
    const PriorPairOptions& options) {
  std::string error;
  Require<OptionError>(options.Check(&error), error);
  const std::set<std::string> wanted(names.begin(), names.end());
  std::vector<const Image*> images;  // in id order (the map's)
  for (const auto& [id, image] : model.images())
    if (wanted.empty() || wanted.count(image.name)) images.push_back(&image);
  std::vector<Eigen::Vector3d> directions;
  for (const Image* image : images)
    directions.push_back(image->ViewingDirection().normalized());

  std::set<std::pair<size_t, size_t>> pairs;  // indices, lower first
  for (size_t i = 0; i < images.size(); ++i) {
    std::vector<std::pair<double, size_t>> by_angle;
    for (size_t j = 0; j < images.size(); ++j) {
      if (j == i) continue;
      const double cosine =
          std::clamp(directions[i].dot(directions[j]), -1.0, 1.0);
      const double angle = std::acos(cosine) * 180.0 / M_PI;
      if (angle <= options.max_angle_deg) by_angle.emplace_back(angle, j);
    }
    const size_t k = std::min<size_t>(options.nearest, by_angle.size());
    std::partial_sort(by_angle.begin(), by_angle.begin() + k, by_angle.end());
    for (size_t n = 0; n < k; ++n)
      pairs.insert(
          {std::min(i, by_angle[n].second), std::max(i, by_angle[n].second)});
  }
  std::vector<std::pair<std::string, std::string>> result;
  for (const auto& [a, b] : pairs)
    result.emplace_back(images[a]->name, images[b]->name);
  return result;
}

}  // namespace ento3d
