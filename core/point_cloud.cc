#include "core/point_cloud.h"

#include <Eigen/Geometry>

namespace ento3d {
namespace {

template <typename T>
bool EmptyOrSized(const std::vector<T>& v, size_t n) {
  return v.empty() || v.size() == n;
}

template <typename T>
void AppendAttribute(std::vector<T>* into, size_t into_size,
                     const std::vector<T>& from, size_t from_size) {
  // An attribute survives an append only if both sides have it.
  if (from_size == 0) return;
  if (into_size == 0) {
    *into = from;
  } else if (into->empty() || from.empty()) {
    into->clear();
  } else {
    into->insert(into->end(), from.begin(), from.end());
  }
}

}  // namespace

bool PointCloud::IsConsistent() const {
  const size_t n = points.size();
  return EmptyOrSized(normals, n) && EmptyOrSized(colors, n) &&
         EmptyOrSized(labels, n);
}

void PointCloud::Append(const PointCloud& other) {
  const size_t n = points.size(), m = other.points.size();
  AppendAttribute(&normals, n, other.normals, m);
  AppendAttribute(&colors, n, other.colors, m);
  AppendAttribute(&labels, n, other.labels, m);
  points.insert(points.end(), other.points.begin(), other.points.end());
}

bool TriangleMesh::IsConsistent() const {
  const size_t n = vertices.size();
  if (!EmptyOrSized(normals, n) || !EmptyOrSized(colors, n) ||
      !EmptyOrSized(face_labels, faces.size())) {
    return false;
  }
  for (const Eigen::Vector3i& f : faces) {
    for (int k = 0; k < 3; ++k) {
      if (f[k] < 0 || static_cast<size_t>(f[k]) >= n) return false;
    }
  }
  return true;
}

void TriangleMesh::Append(const TriangleMesh& other) {
  const int offset = static_cast<int>(vertices.size());
  const size_t n = vertices.size(), m = other.vertices.size();
  AppendAttribute(&normals, n, other.normals, m);
  AppendAttribute(&colors, n, other.colors, m);
  AppendAttribute(&face_labels, faces.size(), other.face_labels,
                  other.faces.size());
  vertices.insert(vertices.end(), other.vertices.begin(), other.vertices.end());
  for (const Eigen::Vector3i& f : other.faces) {
    faces.push_back(f + Eigen::Vector3i::Constant(offset));
  }
}

double TriangleMesh::SurfaceArea() const {
  double area = 0.0;
  for (const Eigen::Vector3i& f : faces) {
    const Eigen::Vector3d a = vertices[f[0]].cast<double>();
    const Eigen::Vector3d b = vertices[f[1]].cast<double>();
    const Eigen::Vector3d c = vertices[f[2]].cast<double>();
    area += 0.5 * (b - a).cross(c - a).norm();
  }
  return area;
}

}  // namespace ento3d
