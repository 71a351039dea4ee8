#include "synth/spatial_order.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace ento3d {
namespace {

// Spreads the low 21 bits of x so that two zero bits separate each bit.
uint64_t SpreadBits(uint64_t x) {
  x &= 0x1fffff;
  x = (x | x << 32) & 0x1f00000000ffffULL;
  x = (x | x << 16) & 0x1f0000ff0000ffULL;
  x = (x | x << 8) & 0x100f00f00f00f00fULL;
  x = (x | x << 4) & 0x10c30c30c30c30c3ULL;
  x = (x | x << 2) & 0x1249249249249249ULL;
  return x;
}

}  // namespace

std::vector<int64_t> SpatialOrder(const std::vector<Eigen::Vector3f>& points) {
  const int64_t n = static_cast<int64_t>(points.size());
  Eigen::Vector3f lo =
      Eigen::Vector3f::Constant(std::numeric_limits<float>::max());
  Eigen::Vector3f hi = -lo;
  for (const Eigen::Vector3f& p : points) {
    if (!p.allFinite()) continue;
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const float extent = std::max((hi - lo).maxCoeff(), 1e-12f);
  const double scale = 2097151.0 / extent;
  std::vector<std::pair<uint64_t, int64_t>> keyed(n);
#pragma omp parallel for schedule(static)
  for (int64_t i = 0; i < n; ++i) {
    const Eigen::Vector3f& p = points[i];
    uint64_t code = std::numeric_limits<uint64_t>::max();
    if (p.allFinite()) {
      const Eigen::Vector3d q = ((p - lo).cast<double>() * scale);
      code = SpreadBits(static_cast<uint64_t>(q.x())) |
             SpreadBits(static_cast<uint64_t>(q.y())) << 1 |
             SpreadBits(static_cast<uint64_t>(q.z())) << 2;
    }
    keyed[i] = {code, i};
  }
  std::sort(keyed.begin(), keyed.end());
  std::vector<int64_t> order(n);
  for (int64_t i = 0; i < n; ++i) order[i] = keyed[i].second;
  return order;
}

}  // namespace ento3d
