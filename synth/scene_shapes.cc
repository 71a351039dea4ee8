#include "synth/scene_shapes.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace ento3d {
namespace {

// Angular step whose chords stay within `tolerance` of a circle of
// `radius`. Half the tolerance per direction: a face's centre sags by about
// the sum of its two edges' sags.
double AngularStep(double radius, double tolerance) {
  const double ratio = std::min(1.0, 0.5 * tolerance / std::max(radius, 1e-9));
  return 2.0 * std::acos(1.0 - ratio);
}

int StepsFor(double angle, double radius, double tolerance, int minimum) {
  return std::max(
      minimum,
      static_cast<int>(std::ceil(angle / AngularStep(radius, tolerance))));
}

Eigen::Vector3d CatmullRom(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                           const Eigen::Vector3d& p2, const Eigen::Vector3d& p3,
                           double t) {
  const double t2 = t * t, t3 = t2 * t;
  return 0.5 * ((2.0 * p1) + (-p0 + p2) * t +
                (2.0 * p0 - 5.0 * p1 + 4.0 * p2 - p3) * t2 +
                (-p0 + 3.0 * p1 - 3.0 * p2 + p3) * t3);
}

Eigen::Vector3d AnyPerpendicular(const Eigen::Vector3d& t) {
  const Eigen::Vector3d a = std::abs(t.x()) < 0.9 ? Eigen::Vector3d::UnitX()
                                                  : Eigen::Vector3d::UnitY();
  return (a - a.dot(t) * t).normalized();
}

void AddFace(TriangleMesh* mesh, int a, int b, int c) {
  mesh->faces.emplace_back(a, b, c);
}

}  // namespace

void ComputeVertexNormals(TriangleMesh* mesh) {
  std::vector<Eigen::Vector3d> sum(mesh->vertices.size(),
                                   Eigen::Vector3d::Zero());
  for (const Eigen::Vector3i& f : mesh->faces) {
    const Eigen::Vector3d a = mesh->vertices[f[0]].cast<double>();
    const Eigen::Vector3d b = mesh->vertices[f[1]].cast<double>();
    const Eigen::Vector3d c = mesh->vertices[f[2]].cast<double>();
    const Eigen::Vector3d n = (b - a).cross(c - a);  // |n| = 2 * area
    for (int k = 0; k < 3; ++k) sum[f[k]] += n;
  }
  mesh->normals.resize(mesh->vertices.size());
  for (size_t i = 0; i < sum.size(); ++i) {
    const double norm = sum[i].norm();
    mesh->normals[i] = norm > 0 ? Eigen::Vector3f((sum[i] / norm).cast<float>())
                                : Eigen::Vector3f::UnitZ();
  }
}

TriangleMesh MakeEllipsoidMesh(const Eigen::Vector3d& centre,
                               const Eigen::Matrix3d& rotation,
                               const Eigen::Vector3d& radii,
                               double tolerance_mm,
                               const RadialProfile& profile) {
  Require<OptionError>(radii.minCoeff() > 0 && tolerance_mm > 0,
                       "ellipsoid: radii and tolerance must be positive");
  // Profiles add curvature along the axis: sample it more densely.
  const int rings =
      StepsFor(M_PI, radii.maxCoeff(), tolerance_mm, 8) * (profile ? 2 : 1);
  const int sides =
      StepsFor(2 * M_PI, std::max(radii.y(), radii.z()), tolerance_mm, 12);
  TriangleMesh mesh;
  auto add_vertex = [&](const Eigen::Vector3d& local) {
    mesh.vertices.push_back((centre + rotation * local).cast<float>());
  };
  add_vertex({radii.x(), 0, 0});  // pole at +x
  for (int i = 1; i < rings; ++i) {
    const double theta = M_PI * i / rings;
    const double s = std::cos(theta);
    const double rho = std::sin(theta) * (profile ? profile(s) : 1.0);
    for (int j = 0; j < sides; ++j) {
      const double phi = 2 * M_PI * j / sides;
      add_vertex({radii.x() * s, radii.y() * rho * std::cos(phi),
                  radii.z() * rho * std::sin(phi)});
    }
  }
  add_vertex({-radii.x(), 0, 0});  // pole at -x
  const int last = static_cast<int>(mesh.vertices.size()) - 1;
  auto ring = [&](int i, int j) { return 1 + (i - 1) * sides + (j % sides); };
  for (int j = 0; j < sides; ++j) {
    AddFace(&mesh, 0, ring(1, j), ring(1, j + 1));
    AddFace(&mesh, last, ring(rings - 1, j + 1), ring(rings - 1, j));
  }
  for (int i = 1; i + 1 < rings; ++i) {
    for (int j = 0; j < sides; ++j) {
      AddFace(&mesh, ring(i, j), ring(i + 1, j), ring(i + 1, j + 1));
      AddFace(&mesh, ring(i, j), ring(i + 1, j + 1), ring(i, j + 1));
    }
  }
  // Orient every face outward (the shape is star-shaped about its centre).
  const Eigen::Vector3f c = centre.cast<float>();
  for (Eigen::Vector3i& f : mesh.faces) {
    const Eigen::Vector3f a = mesh.vertices[f[0]], b = mesh.vertices[f[1]],
                          d = mesh.vertices[f[2]];
    if ((b - a).cross(d - a).dot((a + b + d) / 3.0f - c) < 0) {
      std::swap(f[1], f[2]);
    }
  }
  ComputeVertexNormals(&mesh);
  return mesh;
}

TriangleMesh MakeTubeMesh(const std::vector<Eigen::Vector3d>& points,
                          const std::vector<double>& radii,
                          double tolerance_mm) {
  Require<OptionError>(points.size() >= 2 && radii.size() == points.size(),
                       "tube: needs at least 2 points and one radius each");
  const double max_radius = *std::max_element(radii.begin(), radii.end());
  Require<OptionError>(
      *std::min_element(radii.begin(), radii.end()) > 0 && tolerance_mm > 0,
      "tube: radii and tolerance must be positive");
  // Centre line samples, about a radius apart (bends stay smooth).
  std::vector<Eigen::Vector3d> centres;
  std::vector<double> sample_radii;
  const int n = static_cast<int>(points.size());
  for (int i = 0; i + 1 < n; ++i) {
    const Eigen::Vector3d& p0 = points[std::max(0, i - 1)];
    const Eigen::Vector3d& p3 = points[std::min(n - 1, i + 2)];
    const double length = (points[i + 1] - points[i]).norm();
    const double step = std::clamp(2.0 * max_radius, 0.03, 0.15);
    const int steps = std::max(2, static_cast<int>(std::ceil(length / step)));
    for (int k = 0; k < steps; ++k) {
      const double t = static_cast<double>(k) / steps;
      centres.push_back(CatmullRom(p0, points[i], points[i + 1], p3, t));
      sample_radii.push_back(radii[i] + t * (radii[i + 1] - radii[i]));
    }
  }
  centres.push_back(points.back());
  sample_radii.push_back(radii.back());

  const int rings = static_cast<int>(centres.size());
  const int sides = StepsFor(2 * M_PI, max_radius, tolerance_mm, 8);
  TriangleMesh mesh;
  std::vector<Eigen::Vector3d> tangents(rings);
  for (int k = 0; k < rings; ++k) {
    tangents[k] =
        (centres[std::min(rings - 1, k + 1)] - centres[std::max(0, k - 1)])
            .normalized();
  }
  // Parallel-transported frames: no twist along the tube.
  Eigen::Vector3d normal = AnyPerpendicular(tangents[0]);
  for (int k = 0; k < rings; ++k) {
    const Eigen::Vector3d& t = tangents[k];
    normal = (normal - normal.dot(t) * t).normalized();
    const Eigen::Vector3d binormal = t.cross(normal);
    for (int j = 0; j < sides; ++j) {
      const double phi = 2 * M_PI * j / sides;
      mesh.vertices.push_back(
          (centres[k] + sample_radii[k] *
                            (std::cos(phi) * normal + std::sin(phi) * binormal))
              .cast<float>());
    }
  }
  auto at = [&](int k, int j) { return k * sides + (j % sides); };
  for (int k = 0; k + 1 < rings; ++k) {
    for (int j = 0; j < sides; ++j) {
      AddFace(&mesh, at(k, j), at(k, j + 1), at(k + 1, j + 1));
      AddFace(&mesh, at(k, j), at(k + 1, j + 1), at(k + 1, j));
    }
  }
  const int start = static_cast<int>(mesh.vertices.size());
  mesh.vertices.push_back(centres.front().cast<float>());
  const int tip = start + 1;
  mesh.vertices.push_back(
      (centres.back() + sample_radii.back() * tangents.back()).cast<float>());
  for (int j = 0; j < sides; ++j) {
    AddFace(&mesh, start, at(0, j + 1), at(0, j));
    AddFace(&mesh, tip, at(rings - 1, j), at(rings - 1, j + 1));
  }
  ComputeVertexNormals(&mesh);
  return mesh;
}

TriangleMesh MakeSlabMesh(const Eigen::Vector3d& origin,
                          const Eigen::Vector3d& u, const Eigen::Vector3d& v,
                          double length,
                          const std::function<double(double)>& half_width,
                          const std::function<double(double)>& centre,
                          double thickness, int length_steps, int width_steps) {
  Require<OptionError>(
      length > 0 && thickness > 0 && length_steps > 0 && width_steps > 0,
      "slab: length, thickness and steps must be positive");
  const Eigen::Vector3d w = u.cross(v).normalized();
  const int row = width_steps + 1;
  const int layer = (length_steps + 1) * row;
  TriangleMesh mesh;
  // Top layer (+w) then bottom layer (-w), row-major in (s, t).
  for (const double side : {0.5, -0.5}) {
    for (int i = 0; i <= length_steps; ++i) {
      const double s = static_cast<double>(i) / length_steps;
      Require<OptionError>(half_width(s) > 0,
                           "slab: half width must stay positive");
      for (int j = 0; j <= width_steps; ++j) {
        const double t = -1.0 + 2.0 * j / width_steps;
        mesh.vertices.push_back((origin + s * length * u +
                                 (centre(s) + t * half_width(s)) * v +
                                 side * thickness * w)
                                    .cast<float>());
      }
    }
  }
  for (int i = 0; i < length_steps; ++i) {
    for (int j = 0; j < width_steps; ++j) {
      const int a = i * row + j;
      // (s, t) runs counter-clockwise seen from +w: top faces face +w.
      AddFace(&mesh, a, a + row, a + row + 1);
      AddFace(&mesh, a, a + row + 1, a + 1);
      AddFace(&mesh, layer + a, layer + a + row + 1, layer + a + row);
      AddFace(&mesh, layer + a, layer + a + 1, layer + a + row + 1);
    }
  }
  // The rim, counter-clockwise seen from +w: t = -1 edge, s = 1 edge,
  // t = 1 edge back, s = 0 edge back.
  std::vector<int> rim;
  for (int i = 0; i < length_steps; ++i) rim.push_back(i * row);
  for (int j = 0; j < width_steps; ++j) rim.push_back(length_steps * row + j);
  for (int i = length_steps; i > 0; --i) rim.push_back(i * row + width_steps);
  for (int j = width_steps; j > 0; --j) rim.push_back(j);
  for (size_t k = 0; k < rim.size(); ++k) {
    const int p = rim[k], q = rim[(k + 1) % rim.size()];
    // Edge direction x w points outward for a counter-clockwise rim.
    AddFace(&mesh, p, layer + p, layer + q);
    AddFace(&mesh, p, layer + q, q);
  }
  ComputeVertexNormals(&mesh);
  return mesh;
}

}  // namespace ento3d
