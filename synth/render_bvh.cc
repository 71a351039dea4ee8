#include "synth/render_bvh.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace ento3d {
namespace {

constexpr int kLeafSize = 4;
constexpr int kMaxDepth = 64;

// Entry distance of the ray into the box, or +inf when it misses within
// (t_min, t_max).
inline float BoxEntry(const Eigen::Vector3f& lo, const Eigen::Vector3f& hi,
                      const Eigen::Vector3f& origin,
                      const Eigen::Vector3f& inv_dir, float t_min,
                      float t_max) {
  float t0 = t_min, t1 = t_max;
  for (int k = 0; k < 3; ++k) {
    float a = (lo[k] - origin[k]) * inv_dir[k];
    float b = (hi[k] - origin[k]) * inv_dir[k];
    if (a > b) std::swap(a, b);
    t0 = a > t0 ? a : t0;
    t1 = b < t1 ? b : t1;
    if (t0 > t1) return std::numeric_limits<float>::infinity();
  }
  return t0;
}

}  // namespace

RayBvh::RayBvh(const TriangleMesh& mesh) {
  const int n = static_cast<int>(mesh.faces.size());
  std::vector<Eigen::Vector3f> centres(n);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3i& f = mesh.faces[i];
    centres[i] =
        (mesh.vertices[f[0]] + mesh.vertices[f[1]] + mesh.vertices[f[2]]) / 3;
  }
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  nodes_.reserve(2 * n / kLeafSize + 1);
  triangles_.reserve(n);
  if (n > 0) Build(&order, centres, 0, n, mesh);
  bounds_.setEmpty();
  for (const Eigen::Vector3f& v : mesh.vertices) bounds_.extend(v);
}

int RayBvh::Build(std::vector<int>* order,
                  const std::vector<Eigen::Vector3f>& centres, int begin,
                  int end, const TriangleMesh& mesh) {
  const int index = static_cast<int>(nodes_.size());
  nodes_.emplace_back();
  Eigen::AlignedBox3f box, centre_box;
  for (int i = begin; i < end; ++i) {
    const Eigen::Vector3i& f = mesh.faces[(*order)[i]];
    for (int k = 0; k < 3; ++k) box.extend(mesh.vertices[f[k]]);
    centre_box.extend(centres[(*order)[i]]);
  }
  // A little slack so that rays grazing a flat node are not lost to
  // rounding.
  const Eigen::Vector3f pad = Eigen::Vector3f::Constant(1e-5f);
  nodes_[index].lo = box.min() - pad;
  nodes_[index].hi = box.max() + pad;
  const Eigen::Vector3f extent = centre_box.sizes();
  if (end - begin <= kLeafSize || extent.maxCoeff() <= 0) {
    nodes_[index].first = static_cast<int>(triangles_.size());
    nodes_[index].count = end - begin;
    for (int i = begin; i < end; ++i) {
      const int face = (*order)[i];
      const Eigen::Vector3i& f = mesh.faces[face];
      const Eigen::Vector3f& v0 = mesh.vertices[f[0]];
      triangles_.push_back(
          {v0, mesh.vertices[f[1]] - v0, mesh.vertices[f[2]] - v0, face});
    }
    return index;
  }
  int axis = 0;
  extent.maxCoeff(&axis);
  const int mid = (begin + end) / 2;
  std::nth_element(
      order->begin() + begin, order->begin() + mid, order->begin() + end,
      [&](int a, int b) { return centres[a][axis] < centres[b][axis]; });
  Build(order, centres, begin, mid, mesh);
  const int right = Build(order, centres, mid, end, mesh);
  nodes_[index].first = right;
  return index;
}

bool RayBvh::Intersect(const Eigen::Vector3f& origin,
                       const Eigen::Vector3f& direction, float t_min,
                       float t_max, RayHit* hit) const {
  if (nodes_.empty()) return false;
  const Eigen::Vector3f inv_dir(1.0f / direction.x(), 1.0f / direction.y(),
                                1.0f / direction.z());
  float best = t_max;
  bool found = false;
  int stack[kMaxDepth];
  int top = 0;
  if (BoxEntry(nodes_[0].lo, nodes_[0].hi, origin, inv_dir, t_min, best) ==
      std::numeric_limits<float>::infinity()) {
    return false;
  }
  stack[top++] = 0;
  while (top > 0) {
    const Node& node = nodes_[stack[--top]];
    if (node.count > 0) {
      for (int i = node.first; i < node.first + node.count; ++i) {
        const Triangle& tri = triangles_[i];
        // Moller-Trumbore.
        const Eigen::Vector3f p = direction.cross(tri.e2);
        const float det = tri.e1.dot(p);
        if (std::abs(det) < 1e-20f) continue;
        const float inv_det = 1.0f / det;
        const Eigen::Vector3f s = origin - tri.v0;
        const float u = s.dot(p) * inv_det;
        if (u < -1e-6f || u > 1.0f + 1e-6f) continue;
        const Eigen::Vector3f q = s.cross(tri.e1);
        const float v = direction.dot(q) * inv_det;
        if (v < -1e-6f || u + v > 1.0f + 1e-6f) continue;
        const float t = tri.e2.dot(q) * inv_det;
        if (t <= t_min || t >= best) continue;
        best = t;
        found = true;
        hit->t = t;
        hit->triangle = tri.face;
        hit->u = u;
        hit->v = v;
      }
      continue;
    }
    const int left = static_cast<int>(&node - nodes_.data()) + 1;
    const int right = node.first;
    const float t_left = BoxEntry(nodes_[left].lo, nodes_[left].hi, origin,
                                  inv_dir, t_min, best);
    const float t_right = BoxEntry(nodes_[right].lo, nodes_[right].hi, origin,
                                   inv_dir, t_min, best);
    const float inf = std::numeric_limits<float>::infinity();
    // Push the farther child first so the nearer one is searched first.
    if (t_left <= t_right) {
      if (t_right != inf) stack[top++] = right;
      if (t_left != inf) stack[top++] = left;
    } else {
      if (t_left != inf) stack[top++] = left;
      if (t_right != inf) stack[top++] = right;
    }
  }
  return found;
}

}  // namespace ento3d
