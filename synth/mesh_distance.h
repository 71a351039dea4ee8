// Exact distances from points to a triangle mesh: Ericson's closest point on
// a triangle, accelerated by a bounding-volume hierarchy over the faces.
// Used by the metrics to score clouds and meshes against the true surface.
#pragma once

#include <cstdint>
#include <limits>
#include <vector>

#include <Eigen/Core>

#include "core/point_cloud.h"

namespace ento3d {

// The point of triangle (a, b, c) closest to p (Ericson, Real-Time Collision
// Detection, 5.1.5). Exact for degenerate triangles too.
Eigen::Vector3d ClosestPointOnTriangle(const Eigen::Vector3d& p,
                                       const Eigen::Vector3d& a,
                                       const Eigen::Vector3d& b,
                                       const Eigen::Vector3d& c);

struct MeshHit {
  double distance = std::numeric_limits<double>::infinity();  // millimetres
  int32_t face = -1;  // index into the mesh's faces; -1 when none was found
  Eigen::Vector3d closest_point = Eigen::Vector3d::Zero();
};

// A BVH over a mesh's triangles (median splits, a few faces per leaf). It
// copies the triangles, so the mesh need not outlive it. Queries are
// thread-safe.
class TriangleBvh {
 public:
  // Throws Error when the mesh has no faces or an index is out of range.
  explicit TriangleBvh(const TriangleMesh& mesh);

  // The closest point of the mesh to `point`. `hint_face` (a face likely to
  // be close, such as the previous query's) only speeds the search up.
  MeshHit Closest(const Eigen::Vector3d& point, int32_t hint_face = -1) const;

  size_t num_faces() const { return face_ids_.size(); }

 private:
  struct Node {
    Eigen::Vector3f lo, hi;  // bounding box
    int32_t first = 0;       // leaf: first triangle; inner: right child
    int32_t count = 0;       // leaf: triangle count; inner: 0
  };
  int32_t Build(std::vector<int32_t>* order,
                const std::vector<Eigen::Vector3f>& centroids, int32_t begin,
                int32_t end);
  double FaceDistanceSq(int32_t slot, const Eigen::Vector3d& p,
                        Eigen::Vector3d* closest) const;

  std::vector<Node> nodes_;
  // Triangles in leaf order, and the original face index of each slot.
  std::vector<Eigen::Vector3f> a_, b_, c_;
  std::vector<int32_t> face_ids_;
  std::vector<int32_t> slot_of_face_;
};

// Closest distances (mm) and faces for many points, in parallel. `faces` may
// be null. Points are visited in spatially coherent order for speed.
void ClosestDistances(const TriangleBvh& bvh,
                      const std::vector<Eigen::Vector3f>& points,
                      std::vector<float>* distances,
                      std::vector<int32_t>* faces);

}  // namespace ento3d
