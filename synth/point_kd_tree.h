// Nearest neighbours in a point cloud: a k-d tree (median splits on the
// widest axis, small leaves, points stored in leaf order for locality) whose
// nodes keep tight bounding boxes. The boxes matter for the clouds scored
// here: points on a few planes or thin parts leave split-plane bounds loose
// in the axis never split, and queries far from the cloud (on a part the
// reconstruction lost) would then visit most of it.
#pragma once

#include <cstdint>
#include <limits>
#include <vector>

#include <Eigen/Core>

namespace ento3d {

struct NearestPoint {
  float distance = std::numeric_limits<float>::infinity();  // millimetres
  int64_t index = -1;  // into the points the tree was built from; -1 if none
};

class PointKdTree {
 public:
  // Copies the points; non-finite points are left out of the tree. An empty
  // set is allowed: every query then finds nothing.
  explicit PointKdTree(const std::vector<Eigen::Vector3f>& points);

  // The nearest point to `query`. Thread-safe.
  NearestPoint Nearest(const Eigen::Vector3f& query) const;

  size_t size() const { return points_.size(); }

 private:
  struct Node {
    Eigen::Vector3f lo, hi;  // bounding box of the node's points
    int64_t first = 0;       // leaf: first point; inner: right child
    int64_t count = 0;       // leaf: point count; inner: 0
  };
  struct Entry {
    Eigen::Vector3f point;
    int64_t id;
  };
  void Build(std::vector<Entry>* entries, int64_t index, int64_t begin,
             int64_t end);

  std::vector<Node> nodes_;
  std::vector<Eigen::Vector3f> points_;  // in leaf order
  std::vector<int64_t> ids_;             // original index of each point
};

// Nearest-neighbour distances (mm) from each query to the tree's points, in
// parallel; infinity when the tree is empty.
void NearestDistances(const PointKdTree& tree,
                      const std::vector<Eigen::Vector3f>& queries,
                      std::vector<float>* distances);

}  // namespace ento3d
