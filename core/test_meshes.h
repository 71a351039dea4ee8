// Small meshes whose distances, areas and volumes are known by hand, for the
// metrics tests only (not linked into the library).
#pragma once

#include <map>
#include <utility>

#include <Eigen/Core>

#include "core/point_cloud.h"

namespace ento3d::testing {

// An axis-aligned cube of side `side` centred at `centre`, 12 outward
// (counter-clockwise seen from outside) triangles, 8 shared vertices.
inline TriangleMesh MakeCube(
    double side = 1.0, const Eigen::Vector3f& centre = Eigen::Vector3f::Zero(),
    int label = -1) {
  TriangleMesh mesh;
  const float h = static_cast<float>(side / 2);
  for (int i = 0; i < 8; ++i) {
    mesh.vertices.push_back(centre + Eigen::Vector3f((i & 1) ? h : -h,
                                                     (i & 2) ? h : -h,
                                                     (i & 4) ? h : -h));
  }
  // Two triangles per face, listed as quads in outward order.
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                           {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) {
    mesh.faces.emplace_back(q[0], q[1], q[2]);
    mesh.faces.emplace_back(q[0], q[2], q[3]);
  }
  if (label >= 0) mesh.face_labels.assign(mesh.faces.size(), label);
  return mesh;
}

// A square of side `side` in the plane z = 0 centred at the origin, normal +z.
inline TriangleMesh MakeSquare(double side) {
  TriangleMesh mesh;
  const float h = static_cast<float>(side / 2);
  mesh.vertices = {{-h, -h, 0}, {h, -h, 0}, {h, h, 0}, {-h, h, 0}};
  mesh.faces = {{0, 1, 2}, {0, 2, 3}};
  return mesh;
}

// An icosphere of radius `radius`: an icosahedron subdivided `levels` times,
// vertices pushed onto the sphere, outward faces.
inline TriangleMesh MakeIcosphere(double radius, int levels) {
  TriangleMesh mesh;
  const float t = (1.0f + std::sqrt(5.0f)) / 2.0f;
  mesh.vertices = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0},
                   {0, -1, t}, {0, 1, t}, {0, -1, -t}, {0, 1, -t},
                   {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  mesh.faces = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (int level = 0; level < levels; ++level) {
    std::map<std::pair<int, int>, int> midpoints;
    auto midpoint = [&](int a, int b) {
      const std::pair<int, int> key(std::min(a, b), std::max(a, b));
      const auto it = midpoints.find(key);
      if (it != midpoints.end()) return it->second;
      mesh.vertices.push_back(0.5f * (mesh.vertices[a] + mesh.vertices[b]));
      const int index = static_cast<int>(mesh.vertices.size()) - 1;
      midpoints[key] = index;
      return index;
    };
    std::vector<Eigen::Vector3i> faces;
    for (const Eigen::Vector3i& f : mesh.faces) {
      const int ab = midpoint(f[0], f[1]), bc = midpoint(f[1], f[2]),
                ca = midpoint(f[2], f[0]);
      faces.emplace_back(f[0], ab, ca);
      faces.emplace_back(f[1], bc, ab);
      faces.emplace_back(f[2], ca, bc);
      faces.emplace_back(ab, bc, ca);
    }
    mesh.faces = faces;
  }
  for (Eigen::Vector3f& v : mesh.vertices) {
    v = v.normalized() * static_cast<float>(radius);
  }
  return mesh;
}

}  // namespace ento3d::testing
