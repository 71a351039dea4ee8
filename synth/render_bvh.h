// A bounding volume hierarchy over one mesh's triangles, for casting rays
// against the specimen's exact (tessellated) surface.
#pragma once

#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "core/point_cloud.h"

namespace ento3d {

struct RayHit {
  float t = 0;         // ray parameter: point = origin + t * direction
  int triangle = -1;   // face index in the mesh
  float u = 0, v = 0;  // barycentric weights of vertices 1 and 2
};

class RayBvh {
 public:
  // Keeps no reference to `mesh`.
  explicit RayBvh(const TriangleMesh& mesh);

  // The closest hit with t_min < t < t_max (the direction need not be unit
  // length; t is in its units). False when there is none.
  bool Intersect(const Eigen::Vector3f& origin,
                 const Eigen::Vector3f& direction, float t_min, float t_max,
                 RayHit* hit) const;

  const Eigen::AlignedBox3f& bounds() const { return bounds_; }

 private:
  struct Node {
    Eigen::Vector3f lo, hi;
    int first = 0;  // leaf: first triangle slot; inner: right child index
    int count = 0;  // leaf: triangle count; inner: 0 (left child is next)
  };
  struct Triangle {
    Eigen::Vector3f v0, e1, e2;
    int face = 0;
  };
  int Build(std::vector<int>* order,
            const std::vector<Eigen::Vector3f>& centres, int begin, int end,
            const TriangleMesh& mesh);

  std::vector<Node> nodes_;
  std::vector<Triangle> triangles_;
  Eigen::AlignedBox3f bounds_;
};

}  // namespace ento3d
