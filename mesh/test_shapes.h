// Analytic shapes for mesh tests and benchmarks: sampled clouds with exact
// normals (fixed seeds) and small exact meshes. Header-only; not part of the
// library's API.
#pragma once

#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <map>
#include <random>
#include <utility>

#include "core/point_cloud.h"

namespace ento3d::testing {

// Uniform samples of an ellipsoid's surface (exact for a sphere; by
// rejection on the area element otherwise), outward normals, Gaussian noise
// of `noise_mm` along the normal.
inline PointCloud SampleEllipsoid(size_t n, const Eigen::Vector3d& radii,
                                  double noise_mm = 0.0, uint32_t seed = 1) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  const double max_scale = radii.maxCoeff() * radii.maxCoeff();
  PointCloud cloud;
  while (cloud.size() < n) {
    Eigen::Vector3d u(gauss(rng), gauss(rng), gauss(rng));
    if (u.norm() < 1e-9) continue;
    u.normalize();
    // Area element of x = radii .* u relative to the sphere's.
    const Eigen::Vector3d g(u.x() / radii.x(), u.y() / radii.y(),
                            u.z() / radii.z());
    const double element = radii.prod() * g.norm() / max_scale;  // <= 1
    if (uniform(rng) > element) continue;
    const Eigen::Vector3d normal = g.normalized();
    const Eigen::Vector3d p =
        radii.cwiseProduct(u) + noise_mm * gauss(rng) * normal;
    cloud.points.push_back(p.cast<float>());
    cloud.normals.push_back(normal.cast<float>());
  }
  return cloud;
}

// A torus around z: major radius R, minor radius r, uniform samples.
inline PointCloud SampleTorus(size_t n, double major, double minor,
                              uint32_t seed = 2) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> angle(0.0, 2.0 * M_PI);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  PointCloud cloud;
  while (cloud.size() < n) {
    const double theta = angle(rng), phi = angle(rng);
    if (uniform(rng) > (major + minor * std::cos(phi)) / (major + minor))
      continue;
    const Eigen::Vector3d normal(std::cos(phi) * std::cos(theta),
                                 std::cos(phi) * std::sin(theta),
                                 std::sin(phi));
    const Eigen::Vector3d centre(major * std::cos(theta),
                                 major * std::sin(theta), 0.0);
    cloud.points.push_back((centre + minor * normal).cast<float>());
    cloud.normals.push_back(normal.cast<float>());
  }
  return cloud;
}

// A capsule along z from 0 to `length` (hemispherical caps included), radius
// `radius`: like a leg segment. Regular rings, `spacing` apart.
inline PointCloud SampleCapsule(double radius, double length, double spacing) {
  PointCloud cloud;
  const int around = std::max(6, int(std::round(2 * M_PI * radius / spacing)));
  auto ring = [&](double z, double ring_radius, const Eigen::Vector3d& axis_n,
                  double offset) {
    const int count =
        std::max(1, int(std::round(around * ring_radius / radius)));
    for (int k = 0; k < count; ++k) {
      const double a = 2 * M_PI * (k + offset) / count;
      const Eigen::Vector3d radial(std::cos(a), std::sin(a), 0.0);
      const Eigen::Vector3d p = Eigen::Vector3d(0, 0, z) + ring_radius * radial;
      const Eigen::Vector3d normal =
          (ring_radius / radius * radial + axis_n).normalized();
      cloud.points.push_back(p.cast<float>());
      cloud.normals.push_back(normal.cast<float>());
    }
  };
  const int rings = std::max(2, int(std::round(length / spacing)));
  for (int i = 0; i <= rings; ++i)
    ring(length * i / rings, radius, Eigen::Vector3d::Zero(), 0.5 * (i % 2));
  const int cap_rings =
      std::max(2, int(std::round(0.5 * M_PI * radius / spacing)));
  for (int i = 1; i <= cap_rings; ++i) {
    const double t = 0.5 * M_PI * i / cap_rings;
    const double rr = radius * std::cos(t), dz = radius * std::sin(t);
    if (i == cap_rings) {
      cloud.points.emplace_back(0.f, 0.f, float(-radius));
      cloud.normals.emplace_back(0.f, 0.f, -1.f);
      cloud.points.emplace_back(0.f, 0.f, float(length + radius));
      cloud.normals.emplace_back(0.f, 0.f, 1.f);
      break;
    }
    ring(-dz, rr, Eigen::Vector3d(0, 0, -std::sin(t)), 0.5 * (i % 2));
    ring(length + dz, rr, Eigen::Vector3d(0, 0, std::sin(t)), 0.5 * (i % 2));
  }
  return cloud;
}

// An axis-aligned box [0, size] as 12 outward triangles.
inline TriangleMesh BoxMesh(const Eigen::Vector3f& size) {
  TriangleMesh mesh;
  for (int i = 0; i < 8; ++i)
    mesh.vertices.emplace_back(i & 1 ? size.x() : 0.f, i & 2 ? size.y() : 0.f,
                               i & 4 ? size.z() : 0.f);
  const int faces[12][3] = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6},
                            {0, 1, 4}, {1, 5, 4}, {2, 6, 3}, {3, 6, 7},
                            {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  for (const auto& f : faces) mesh.faces.emplace_back(f[0], f[1], f[2]);
  return mesh;
}

// An icosphere of radius `radius`: 20 * 4^subdivisions faces.
inline TriangleMesh IcoSphere(int subdivisions, float radius = 1.0f) {
  const float t = (1.0f + std::sqrt(5.0f)) / 2.0f;
  TriangleMesh mesh;
  const float v[12][3] = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0},
                          {0, -1, t}, {0, 1, t}, {0, -1, -t}, {0, 1, -t},
                          {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  for (const auto& p : v)
    mesh.vertices.push_back(Eigen::Vector3f(p[0], p[1], p[2]).normalized());
  const int f[20][3] = {{0, 11, 5},  {0, 5, 1},  {0, 1, 7},  {0, 7, 10},
                        {0, 10, 11}, {1, 5, 9},  {5, 11, 4}, {11, 10, 2},
                        {10, 7, 6},  {7, 1, 8},  {3, 9, 4},  {3, 4, 2},
                        {3, 2, 6},   {3, 6, 8},  {3, 8, 9},  {4, 9, 5},
                        {2, 4, 11},  {6, 2, 10}, {8, 6, 7},  {9, 8, 1}};
  for (const auto& face : f) mesh.faces.emplace_back(face[0], face[1], face[2]);
  for (int s = 0; s < subdivisions; ++s) {
    std::map<std::pair<int, int>, int> midpoints;
    auto midpoint = [&](int a, int b) {
      const auto key = std::minmax(a, b);
      const auto it = midpoints.find(key);
      if (it != midpoints.end()) return it->second;
      mesh.vertices.push_back(
          (mesh.vertices[a] + mesh.vertices[b]).normalized());
      const int index = int(mesh.vertices.size()) - 1;
      midpoints.emplace(key, index);
      return index;
    };
    std::vector<Eigen::Vector3i> faces;
    for (const Eigen::Vector3i& face : mesh.faces) {
      const int ab = midpoint(face[0], face[1]);
      const int bc = midpoint(face[1], face[2]);
      const int ca = midpoint(face[2], face[0]);
      faces.emplace_back(face[0], ab, ca);
      faces.emplace_back(face[1], bc, ab);
      faces.emplace_back(face[2], ca, bc);
      faces.emplace_back(ab, bc, ca);
    }
    mesh.faces = std::move(faces);
  }
  for (Eigen::Vector3f& p : mesh.vertices) p *= radius;
  return mesh;
}

}  // namespace ento3d::testing
