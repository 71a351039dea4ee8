#include "mesh/mesh_measure.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <numeric>

#include <Eigen/Eigenvalues>
#include <nlohmann/json.hpp>

#include "core/error.h"

namespace ento3d {
namespace {

// Second moment of the surface about `origin`: for a triangle of area A,
// the integral of x x^T is A/12 (sum v v^T + 9 m m^T), m its centroid.
Eigen::Matrix3d SurfaceCovariance(const TriangleMesh& mesh,
                                  Eigen::Vector3d* centroid) {
  double area = 0.0;
  Eigen::Vector3d first = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3i& f : mesh.faces) {
    const Eigen::Vector3d a = mesh.vertices[f[0]].cast<double>();
    const Eigen::Vector3d b = mesh.vertices[f[1]].cast<double>();
    const Eigen::Vector3d c = mesh.vertices[f[2]].cast<double>();
    const double t = 0.5 * (b - a).cross(c - a).norm();
    area += t;
    first += t * (a + b + c) / 3.0;
  }
  *centroid =
      area > 0.0 ? Eigen::Vector3d(first / area) : Eigen::Vector3d::Zero();
  Eigen::Matrix3d second = Eigen::Matrix3d::Zero();
  for (const Eigen::Vector3i& f : mesh.faces) {
    const Eigen::Vector3d a = mesh.vertices[f[0]].cast<double>() - *centroid;
    const Eigen::Vector3d b = mesh.vertices[f[1]].cast<double>() - *centroid;
    const Eigen::Vector3d c = mesh.vertices[f[2]].cast<double>() - *centroid;
    const double t = 0.5 * (b - a).cross(c - a).norm();
    const Eigen::Vector3d m = (a + b + c) / 3.0;
    second += t / 12.0 *
              (a * a.transpose() + b * b.transpose() + c * c.transpose() +
               9.0 * m * m.transpose());
  }
  return area > 0.0 ? Eigen::Matrix3d(second / area) : second;
}

}  // namespace

MeshMeasurements MeasureMesh(const TriangleMesh& mesh,
                             const std::string& source) {
  RequireValidMesh(mesh, source);
  Require(!mesh.faces.empty(), source,
          ": has no faces; measure a mesh (ento3d mesh makes one from a "
          "cloud)");
  MeshMeasurements m;
  m.source = source;
  m.topology = AnalyzeTopology(mesh);
  Require(
      m.topology.non_manifold_edges == 0 && m.topology.degenerate_faces == 0,
      source, ": is not manifold (", m.topology.non_manifold_edges,
      " edges shared by three or more faces, ", m.topology.degenerate_faces,
      " degenerate faces): area and volume would be meaningless; repair "
      "it first (ento3d mesh repairs what it writes)");
  m.bbox_min = Eigen::Vector3d::Constant(std::numeric_limits<double>::max());
  m.bbox_max = -m.bbox_min;
  for (const Eigen::Vector3i& f : mesh.faces) {
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d v = mesh.vertices[f[k]].cast<double>();
      m.bbox_min = m.bbox_min.cwiseMin(v);
      m.bbox_max = m.bbox_max.cwiseMax(v);
    }
  }
  m.area_mm2 = mesh.SurfaceArea();
  Eigen::Matrix3d covariance = SurfaceCovariance(mesh, &m.centroid);
  // Symmetric shapes have exactly zero cross terms; rounding noise there
  // would rotate the axes of a degenerate (isotropic) eigenspace at random.
  const double noise = 1e-12 * covariance.trace();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      if (r != c && std::abs(covariance(r, c)) < noise) covariance(r, c) = 0.0;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(covariance);
  Eigen::Matrix3d axes = solver.eigenvectors();
  Eigen::Vector3d lengths;
  for (int k = 0; k < 3; ++k) {
    double lo = std::numeric_limits<double>::max(), hi = -lo;
    for (const Eigen::Vector3i& f : mesh.faces) {
      for (int j = 0; j < 3; ++j) {
        const double s = axes.col(k).dot(mesh.vertices[f[j]].cast<double>());
        lo = std::min(lo, s);
        hi = std::max(hi, s);
      }
    }
    lengths[k] = hi - lo;
  }
  std::array<int, 3> order = {0, 1, 2};
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return lengths[a] > lengths[b]; });
  for (int k = 0; k < 3; ++k) {
    m.axes.col(k) = axes.col(order[k]);
    m.axis_lengths[k] = lengths[order[k]];
  }
  if (m.topology.IsWatertight()) {
    const double volume = SignedVolume(mesh);
    m.has_volume = true;
    m.volume_mm3 = std::abs(volume);
    m.volume_note = volume >= 0.0 ? "closed"
                                  : "closed (faces point inward; sign "
                                    "flipped)";
  } else if (m.topology.border_edges > 0) {
    m.volume_note = StrCat("open: ", m.topology.border_edges,
                           " border edges, so no volume is reported");
  } else if (m.topology.inconsistent_edges > 0) {
    m.volume_note = StrCat("faces are not consistently oriented (",
                           m.topology.inconsistent_edges,
                           " edges), so no volume is reported");
  } else {
    m.volume_note =
        StrCat("not a closed manifold (", m.topology.non_manifold_vertices,
               " pinched vertices), so no volume is reported");
  }
  return m;
}

void AddLandmarkDistances(const LandmarkSet& landmarks,
                          MeshMeasurements* measurements) {
  measurements->landmarks = landmarks;
}

std::string MeshMeasurements::Table() const {
  std::string out;
  char line[256];
  auto add = [&](const char* label, const std::string& value) {
    std::snprintf(line, sizeof(line), "%-22s %s\n", label, value.c_str());
    out += line;
  };
  auto mm = [](double v) {
    char buf[64];
    std::snprintf(buf, sizeof(buf), "%.4f", v);
    return std::string(buf);
  };
  add("mesh", source);
  add("topology", topology.Report());
  const Eigen::Vector3d size = bbox_max - bbox_min;
  add("bounding box (mm)",
      StrCat(mm(size.x()), " x ", mm(size.y()), " x ", mm(size.z())));
  add("principal axes (mm)",
      StrCat(mm(axis_lengths[0]), " x ", mm(axis_lengths[1]), " x ",
             mm(axis_lengths[2])));
  add("surface area (mm^2)", mm(area_mm2));
  add("volume (mm^3)", has_volume
                           ? StrCat(mm(volume_mm3), " (", volume_note, ")")
                           : StrCat("none: ", volume_note));
  for (const Landmark& l : landmarks.landmarks) {
    add(("landmark " + l.name).c_str(),
        StrCat(mm(l.point.xyz.x()), ", ", mm(l.point.xyz.y()), ", ",
               mm(l.point.xyz.z()),
               l.triangulated
                   ? StrCat(" (triangulated, ",
                            mm(l.point.mean_reprojection_error_px), " px, +/- ",
                            mm(std::sqrt(l.point.covariance.trace())), " mm)")
                   : std::string(" (given)")));
  }
  for (const LandmarkDistance& d : landmarks.distances) {
    add(("distance " + d.from + "-" + d.to).c_str(),
        StrCat(mm(d.distance_mm), " mm",
               d.sigma_mm > 0 ? " +/- " + mm(d.sigma_mm) + " mm (1 sigma)"
                              : std::string()));
  }
  return out;
}

std::string MeshMeasurements::Json() const {
  using nlohmann::json;
  auto vec = [](const Eigen::Vector3d& v) {
    return json::array({v.x(), v.y(), v.z()});
  };
  json j;
  j["units"] = "mm";
  j["source"] = source;
  j["topology"] = {{"vertices", topology.vertices},
                   {"faces", topology.faces},
                   {"components", topology.components},
                   {"border_edges", topology.border_edges},
                   {"non_manifold_vertices", topology.non_manifold_vertices},
                   {"watertight", topology.IsWatertight()}};
  j["bounding_box"] = {{"min", vec(bbox_min)},
                       {"max", vec(bbox_max)},
                       {"size", vec(bbox_max - bbox_min)}};
  j["principal_axes"] = json::array();
  for (int k = 0; k < 3; ++k)
    j["principal_axes"].push_back(
        {{"direction", vec(axes.col(k))}, {"length_mm", axis_lengths[k]}});
  j["centroid"] = vec(centroid);
  j["surface_area_mm2"] = area_mm2;
  j["volume_mm3"] = has_volume ? json(volume_mm3) : json(nullptr);
  j["volume_note"] = volume_note;
  j["landmarks"] = json::array();
  for (const Landmark& l : landmarks.landmarks) {
    json e = {{"name", l.name},
              {"xyz", vec(l.point.xyz)},
              {"triangulated", l.triangulated}};
    if (l.triangulated) {
      e["reprojection_error_px"] = l.point.mean_reprojection_error_px;
      e["triangulation_angle_deg"] = l.point.triangulation_angle_deg;
      e["sigma_mm"] = vec(l.point.covariance.diagonal().cwiseSqrt());
    }
    j["landmarks"].push_back(e);
  }
  j["distances"] = json::array();
  for (const LandmarkDistance& d : landmarks.distances)
    j["distances"].push_back({{"from", d.from},
                              {"to", d.to},
                              {"distance_mm", d.distance_mm},
                              {"sigma_mm", d.sigma_mm}});
  return j.dump(2) + "\n";
}

}  // namespace ento3d
