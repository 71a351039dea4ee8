// Point clouds and triangle meshes in millimetres. Optional attributes are
// empty vectors or have one entry per point (vertex, face).
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "core/types.h"

namespace ento3d {

struct PointCloud {
  std::vector<Eigen::Vector3f> points;
  std::vector<Eigen::Vector3f> normals;  // unit length, or empty
  std::vector<Vector3ub> colors;         // or empty
  std::vector<int32_t> labels;           // part label per point, or empty

  size_t size() const { return points.size(); }
  bool empty() const { return points.empty(); }
  bool HasNormals() const { return !normals.empty(); }
  bool HasColors() const { return !colors.empty(); }
  bool HasLabels() const { return !labels.empty(); }
  // False when an attribute's length differs from the point count.
  bool IsConsistent() const;
  void Append(const PointCloud& other);
};

struct TriangleMesh {
  std::vector<Eigen::Vector3f> vertices;
  std::vector<Eigen::Vector3f> normals;  // per vertex, or empty
  std::vector<Vector3ub> colors;         // per vertex, or empty
  std::vector<Eigen::Vector3i> faces;    // vertex indices, counter-clockwise
  std::vector<int32_t> face_labels;      // part label per face, or empty

  bool empty() const { return faces.empty(); }
  // False when a face index is out of range or an attribute's length is off.
  bool IsConsistent() const;
  // Appends another mesh, offsetting its indices.
  void Append(const TriangleMesh& other);
  double SurfaceArea() const;
};

}  // namespace ento3d
