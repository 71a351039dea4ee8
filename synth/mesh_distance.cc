#include "synth/mesh_distance.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "core/error.h"
#include "synth/spatial_order.h"

namespace ento3d {

Eigen::Vector3d ClosestPointOnTriangle(const Eigen::Vector3d& p,
                                       const Eigen::Vector3d& a,
                                       const Eigen::Vector3d& b,
                                       const Eigen::Vector3d& c) {
  // Voronoi regions of the vertices, then the edges, then the face.
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0.0 && d2 <= 0.0) return a;
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0.0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) {
    const double v = d1 / (d1 - d3);
    return a + v * ab;
  }
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0.0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) {
    const double w = d2 / (d2 - d6);
    return a + w * ac;
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0) {
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return b + w * (c - b);
  }
  const double sum = va + vb + vc;
  // A degenerate (zero-area) triangle whose regions all failed: fall back to
  // the closest of its three edges.
  if (!(sum > 0.0)) {
    auto on_segment = [&p](const Eigen::Vector3d& s, const Eigen::Vector3d& e) {
      const Eigen::Vector3d d = e - s;
      const double len_sq = d.squaredNorm();
      const double t =
          len_sq > 0.0 ? std::clamp((p - s).dot(d) / len_sq, 0.0, 1.0) : 0.0;
      return Eigen::Vector3d(s + t * d);
    };
    Eigen::Vector3d best = on_segment(a, b);
    for (const Eigen::Vector3d& q : {on_segment(b, c), on_segment(c, a)}) {
      if ((q - p).squaredNorm() < (best - p).squaredNorm()) best = q;
    }
    return best;
  }
  const double denom = 1.0 / sum;
  return a + ab * (vb * denom) + ac * (vc * denom);
}

namespace {

constexpr int kLeafSize = 4;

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

}  // namespace

TriangleBvh::TriangleBvh(const TriangleMesh& mesh) {
  Require(!mesh.faces.empty(), "TriangleBvh: the mesh has no faces");
  Require(mesh.IsConsistent(),
          "TriangleBvh: the mesh has a face index out of range or attributes "
          "of the wrong length");
  Require(mesh.faces.size() < static_cast<size_t>(INT32_MAX / 2),
          "TriangleBvh: too many faces (", mesh.faces.size(), ")");
  const int32_t n = static_cast<int32_t>(mesh.faces.size());
  std::vector<Eigen::Vector3f> centroids(n);
  for (int32_t f = 0; f < n; ++f) {
    const Eigen::Vector3i& face = mesh.faces[f];
    centroids[f] = (mesh.vertices[face[0]] + mesh.vertices[face[1]] +
                    mesh.vertices[face[2]]) /
                   3.0f;
  }
  std::vector<int32_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  nodes_.reserve(2 * (n / kLeafSize + 1));
  Build(&order, centroids, 0, n);
  face_ids_.resize(n);
  a_.resize(n);
  b_.resize(n);
  c_.resize(n);
  slot_of_face_.resize(n);
  for (int32_t slot = 0; slot < n; ++slot) {
    const int32_t f = order[slot];
    face_ids_[slot] = f;
    slot_of_face_[f] = slot;
    a_[slot] = mesh.vertices[mesh.faces[f][0]];
    b_[slot] = mesh.vertices[mesh.faces[f][1]];
    c_[slot] = mesh.vertices[mesh.faces[f][2]];
  }
  // Boxes, bottom-up: leaves from their triangles, inner nodes from their
  // children.
  for (int32_t i = static_cast<int32_t>(nodes_.size()) - 1; i >= 0; --i) {
    Node& node = nodes_[i];
    if (node.count > 0) {
      node.lo = node.hi = a_[node.first];
      for (int32_t s = node.first; s < node.first + node.count; ++s) {
        for (const Eigen::Vector3f& v : {a_[s], b_[s], c_[s]}) {
          node.lo = node.lo.cwiseMin(v);
          node.hi = node.hi.cwiseMax(v);
        }
      }
    } else {
      const Node& left = nodes_[i + 1];
      const Node& right = nodes_[node.first];
      node.lo = left.lo.cwiseMin(right.lo);
      node.hi = left.hi.cwiseMax(right.hi);
    }
  }
}

// Nodes are stored depth first: an inner node's left child follows it, its
// right child's index is in `first`. Children always come after parents, so
// the bottom-up box pass above can run over the array backwards.
int32_t TriangleBvh::Build(std::vector<int32_t>* order,
                           const std::vector<Eigen::Vector3f>& centroids,
                           int32_t begin, int32_t end) {
  const int32_t index = static_cast<int32_t>(nodes_.size());
  nodes_.emplace_back();
  if (end - begin <= kLeafSize) {
    nodes_[index].first = begin;
    nodes_[index].count = end - begin;
    return index;
  }
  Eigen::Vector3f lo = centroids[(*order)[begin]], hi = lo;
  for (int32_t i = begin; i < end; ++i) {
    lo = lo.cwiseMin(centroids[(*order)[i]]);
    hi = hi.cwiseMax(centroids[(*order)[i]]);
  }
  int axis = 0;
  (hi - lo).maxCoeff(&axis);
  const int32_t mid = begin + (end - begin) / 2;
  std::nth_element(order->begin() + begin, order->begin() + mid,
                   order->begin() + end, [&](int32_t x, int32_t y) {
                     return centroids[x][axis] < centroids[y][axis];
                   });
  Build(order, centroids, begin, mid);
  const int32_t right = Build(order, centroids, mid, end);
  nodes_[index].first = right;
  nodes_[index].count = 0;
  return index;
}

double TriangleBvh::FaceDistanceSq(int32_t slot, const Eigen::Vector3d& p,
                                   Eigen::Vector3d* closest) const {
  *closest =
      ClosestPointOnTriangle(p, a_[slot].cast<double>(),
                             b_[slot].cast<double>(), c_[slot].cast<double>());
  return (*closest - p).squaredNorm();
}

MeshHit TriangleBvh::Closest(const Eigen::Vector3d& point,
                             int32_t hint_face) const {
  MeshHit hit;
  double best_sq = std::numeric_limits<double>::infinity();
  int32_t best_slot = -1;
  Eigen::Vector3d candidate;
  if (hint_face >= 0 &&
      hint_face < static_cast<int32_t>(slot_of_face_.size())) {
    best_slot = slot_of_face_[hint_face];
    best_sq = FaceDistanceSq(best_slot, point, &hit.closest_point);
  }
  const Eigen::Vector3f p = point.cast<float>();
  // A little slack so that float boxes never prune the true closest face.
  const auto pruned = [&best_sq](float box_sq) {
    return box_sq > best_sq * (1.0 + 1e-5) + 1e-12;
  };
  int32_t stack[128];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& node = nodes_[stack[--top]];
    if (pruned(BoxDistanceSq(node.lo, node.hi, p))) continue;
    if (node.count > 0) {
      for (int32_t s = node.first; s < node.first + node.count; ++s) {
        const double d_sq = FaceDistanceSq(s, point, &candidate);
        if (d_sq < best_sq) {
          best_sq = d_sq;
          best_slot = s;
          hit.closest_point = candidate;
        }
      }
      continue;
    }
    const int32_t left = static_cast<int32_t>(&node - nodes_.data()) + 1;
    const int32_t right = node.first;
    const float dl = BoxDistanceSq(nodes_[left].lo, nodes_[left].hi, p);
    const float dr = BoxDistanceSq(nodes_[right].lo, nodes_[right].hi, p);
    // Push the far child first so the near one is searched first.
    if (dl <= dr) {
      if (!pruned(dr)) stack[top++] = right;
      if (!pruned(dl)) stack[top++] = left;
    } else {
      if (!pruned(dl)) stack[top++] = left;
      if (!pruned(dr)) stack[top++] = right;
    }
  }
  if (best_slot >= 0) {
    hit.distance = std::sqrt(best_sq);
    hit.face = face_ids_[best_slot];
  }
  return hit;
}

void ClosestDistances(const TriangleBvh& bvh,
                      const std::vector<Eigen::Vector3f>& points,
                      std::vector<float>* distances,
                      std::vector<int32_t>* faces) {
  const int64_t n = static_cast<int64_t>(points.size());
  distances->assign(n, 0.0f);
  if (faces != nullptr) faces->assign(n, -1);
  const std::vector<int64_t> order = SpatialOrder(points);
#pragma omp parallel
  {
    int32_t hint = -1;
#pragma omp for schedule(dynamic, 4096)
    for (int64_t k = 0; k < n; ++k) {
      const int64_t i = order[k];
      const MeshHit hit = bvh.Closest(points[i].cast<double>(), hint);
      hint = hit.face;
      (*distances)[i] = static_cast<float>(hit.distance);
      if (faces != nullptr) (*faces)[i] = hit.face;
    }
  }
}

}  // namespace ento3d
