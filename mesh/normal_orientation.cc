// Normal orientation by CGAL's minimum spanning tree over a k-NN graph.
#include "mesh/normal_orientation.h"

#include <CGAL/mst_orient_normals.h>
#include <CGAL/property_map.h>

#include <tuple>
#include <vector>

#include "core/error.h"
#include "mesh/internal/cgal_mesh.h"

namespace ento3d {
namespace {

using internal::Point3;
using internal::Vector3;
// Point, normal, index into the input cloud.
using Entry = std::tuple<Point3, Vector3, size_t>;

}  // namespace

size_t OrientNormalsMst(PointCloud* cloud, int k) {
  Require(cloud->HasNormals() && cloud->normals.size() == cloud->size(),
          "normal orientation needs normals: estimate them first");
  Require(k >= 2 && cloud->size() > static_cast<size_t>(k),
          "normal orientation needs more than k = ", k, " points, got ",
          cloud->size());
  std::vector<Entry> entries;
  entries.reserve(cloud->size());
  for (size_t i = 0; i < cloud->size(); ++i) {
    const Eigen::Vector3f& p = cloud->points[i];
    const Eigen::Vector3f& n = cloud->normals[i];
    entries.emplace_back(Point3(p.x(), p.y(), p.z()),
                         Vector3(n.x(), n.y(), n.z()), i);
  }
  const auto unoriented = CGAL::mst_orient_normals(
      entries, k,
      CGAL::parameters::point_map(CGAL::Nth_of_tuple_property_map<0, Entry>())
          .normal_map(CGAL::Nth_of_tuple_property_map<1, Entry>()));
  const size_t kept = static_cast<size_t>(unoriented - entries.begin());
  PointCloud oriented;
  oriented.points.reserve(kept);
  oriented.normals.reserve(kept);
  for (size_t j = 0; j < kept; ++j) {
    const size_t i = std::get<2>(entries[j]);
    const Vector3& n = std::get<1>(entries[j]);
    oriented.points.push_back(cloud->points[i]);
    oriented.normals.emplace_back(static_cast<float>(n.x()),
                                  static_cast<float>(n.y()),
                                  static_cast<float>(n.z()));
    if (cloud->HasColors()) oriented.colors.push_back(cloud->colors[i]);
    if (cloud->HasLabels()) oriented.labels.push_back(cloud->labels[i]);
  }
  const size_t removed = cloud->size() - kept;
  *cloud = std::move(oriented);
  return removed;
}

}  // namespace ento3d
