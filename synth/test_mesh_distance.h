// Test helper (not in the library): exact point-to-mesh distance with a
// uniform grid of triangles, for checking rendered depth against the mesh.
// The metrics module has its own; renderer tests must not depend on it.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "core/point_cloud.h"

namespace ento3d::testing {

// Closest point to p on triangle abc (Ericson, Real-Time Collision
// Detection, 5.1.5).
inline Eigen::Vector3d ClosestPointOnTriangle(const Eigen::Vector3d& p,
                                              const Eigen::Vector3d& a,
                                              const Eigen::Vector3d& b,
                                              const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + d1 / (d1 - d3) * ab;
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + d2 / (d2 - d6) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    return b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b);
  }
  const double denom = 1.0 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

class MeshDistance {
 public:
  MeshDistance(const TriangleMesh& mesh, double cell_mm)
      : mesh_(mesh), cell_(cell_mm) {
    for (size_t f = 0; f < mesh.faces.size(); ++f) {
      Eigen::AlignedBox3d box;
      for (int k = 0; k < 3; ++k) {
        box.extend(mesh.vertices[mesh.faces[f][k]].cast<double>());
      }
      const Eigen::Vector3i lo = Cell(box.min()), hi = Cell(box.max());
      for (int z = lo.z(); z <= hi.z(); ++z)
        for (int y = lo.y(); y <= hi.y(); ++y)
          for (int x = lo.x(); x <= hi.x(); ++x)
            grid_[Key({x, y, z})].push_back(static_cast<int>(f));
    }
  }

  // Distance from p to the mesh if it is below `max_mm` (the search radius
  // is rounded up to whole cells), else infinity. `closest` receives the
  // foot point when found.
  double Distance(const Eigen::Vector3d& p, double max_mm,
                  Eigen::Vector3d* closest = nullptr) const {
    const int reach = static_cast<int>(std::ceil(max_mm / cell_));
    const Eigen::Vector3i c = Cell(p);
    double best = std::numeric_limits<double>::infinity();
    for (int z = -reach; z <= reach; ++z)
      for (int y = -reach; y <= reach; ++y)
        for (int x = -reach; x <= reach; ++x) {
          const auto it = grid_.find(Key(c + Eigen::Vector3i(x, y, z)));
          if (it == grid_.end()) continue;
          for (int f : it->second) {
            const Eigen::Vector3i& t = mesh_.faces[f];
            const Eigen::Vector3d q =
                ClosestPointOnTriangle(p, mesh_.vertices[t[0]].cast<double>(),
                                       mesh_.vertices[t[1]].cast<double>(),
                                       mesh_.vertices[t[2]].cast<double>());
            const double d = (q - p).norm();
            if (d < best) {
              best = d;
              if (closest) *closest = q;
            }
          }
        }
    return best <= max_mm ? best : std::numeric_limits<double>::infinity();
  }

 private:
  Eigen::Vector3i Cell(const Eigen::Vector3d& p) const {
    return (p / cell_).array().floor().cast<int>();
  }
  static int64_t Key(const Eigen::Vector3i& c) {
    return ((static_cast<int64_t>(c.x()) + 4096) << 26) ^
           ((static_cast<int64_t>(c.y()) + 4096) << 13) ^
           (static_cast<int64_t>(c.z()) + 4096);
  }

  const TriangleMesh& mesh_;
  double cell_;
  std::unordered_map<int64_t, std::vector<int>> grid_;
};

}  // namespace ento3d::testing
