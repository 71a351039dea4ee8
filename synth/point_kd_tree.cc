#include "synth/point_kd_tree.h"

#include <algorithm>
#include <cmath>

#include "synth/spatial_order.h"

namespace ento3d {
namespace {

constexpr int64_t kLeafSize = 12;

// Squared distance from p to the box [lo, hi] (0 inside); scalar code so
// that it inlines into the traversal loops, where it is the hottest call.
inline float BoxDistanceSq(const Eigen::Vector3f& lo, const Eigen::Vector3f& hi,
                           const Eigen::Vector3f& p) {
  float sum = 0.0f;
  for (int k = 0; k < 3; ++k) {
    const float d = std::max(std::max(lo[k] - p[k], p[k] - hi[k]), 0.0f);
    sum += d * d;
  }
  return sum;
}

// Nodes of a subtree over n points: fixed by n, so that every subtree's
// place in the array is known before it is built and subtrees can be built
// in parallel.
int64_t NodeCount(int64_t n) {
  if (n <= kLeafSize) return 1;
  return 1 + NodeCount(n / 2) + NodeCount(n - n / 2);
}

}  // namespace

PointKdTree::PointKdTree(const std::vector<Eigen::Vector3f>& points) {
  std::vector<Entry> entries;
  entries.reserve(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    if (points[i].allFinite()) {
      entries.push_back({points[i], static_cast<int64_t>(i)});
    }
  }
  if (entries.empty()) return;
  const int64_t n = static_cast<int64_t>(entries.size());
  nodes_.resize(NodeCount(n));
#pragma omp parallel
#pragma omp single
  Build(&entries, 0, 0, n);
  points_.resize(n);
  ids_.resize(n);
  for (int64_t i = 0; i < n; ++i) {
    points_[i] = entries[i].point;
    ids_[i] = entries[i].id;
  }
}

// Depth-first layout: the left child follows its parent; the right child's
// index is stored in `first`. Large subtrees become OpenMP tasks.
void PointKdTree::Build(std::vector<Entry>* entries, int64_t index,
                        int64_t begin, int64_t end) {
  Node& node = nodes_[index];
  Eigen::Vector3f lo = (*entries)[begin].point, hi = lo;
  for (int64_t i = begin; i < end; ++i) {
    lo = lo.cwiseMin((*entries)[i].point);
    hi = hi.cwiseMax((*entries)[i].point);
  }
  node.lo = lo;
  node.hi = hi;
  if (end - begin <= kLeafSize) {
    node.first = begin;
    node.count = end - begin;
    return;
  }
  int axis = 0;
  (hi - lo).maxCoeff(&axis);
  const int64_t mid = begin + (end - begin) / 2;
  std::nth_element(entries->begin() + begin, entries->begin() + mid,
                   entries->begin() + end,
                   [axis](const Entry& x, const Entry& y) {
                     return x.point[axis] < y.point[axis];
                   });
  const int64_t right = index + 1 + NodeCount(mid - begin);
  node.first = right;
  node.count = 0;
  if (end - begin > 200'000) {
#pragma omp task default(shared) firstprivate(index, begin, mid)
    Build(entries, index + 1, begin, mid);
    Build(entries, right, mid, end);
#pragma omp taskwait
  } else {
    Build(entries, index + 1, begin, mid);
    Build(entries, right, mid, end);
  }
}

NearestPoint PointKdTree::Nearest(const Eigen::Vector3f& query) const {
  NearestPoint result;
  if (points_.empty() || !query.allFinite()) return result;
  float best_sq = std::numeric_limits<float>::infinity();
  int64_t best = -1;
  int64_t stack[128];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const int64_t index = stack[--top];
    const Node& node = nodes_[index];
    if (BoxDistanceSq(node.lo, node.hi, query) >= best_sq) continue;
    if (node.count > 0) {
      for (int64_t i = node.first; i < node.first + node.count; ++i) {
        const float d_sq = (points_[i] - query).squaredNorm();
        if (d_sq < best_sq) {
          best_sq = d_sq;
          best = i;
        }
      }
      continue;
    }
    const int64_t left = index + 1, right = node.first;
    const float dl = BoxDistanceSq(nodes_[left].lo, nodes_[left].hi, query);
    const float dr = BoxDistanceSq(nodes_[right].lo, nodes_[right].hi, query);
    // Push the far child first so that the near one is searched first.
    if (dl <= dr) {
      if (dr < best_sq) stack[top++] = right;
      if (dl < best_sq) stack[top++] = left;
    } else {
      if (dl < best_sq) stack[top++] = left;
      if (dr < best_sq) stack[top++] = right;
    }
  }
  if (best >= 0) {
    result.distance = std::sqrt(best_sq);
    result.index = ids_[best];
  }
  return result;
}

void NearestDistances(const PointKdTree& tree,
                      const std::vector<Eigen::Vector3f>& queries,
                      std::vector<float>* distances) {
  const int64_t n = static_cast<int64_t>(queries.size());
  distances->assign(n, std::numeric_limits<float>::infinity());
  if (tree.size() == 0) return;
  const std::vector<int64_t> order = SpatialOrder(queries);
#pragma omp parallel for schedule(dynamic, 4096)
  for (int64_t k = 0; k < n; ++k) {
    const int64_t i = order[k];
    (*distances)[i] = tree.Nearest(queries[i]).distance;
  }
}

}  // namespace ento3d
