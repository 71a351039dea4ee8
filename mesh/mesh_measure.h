// Morphometrics of a mesh in millimetres: bounding box, principal-axis
// lengths, surface area, volume (only when the mesh is watertight: an open
// mesh has none, and says so), and distances between landmarks.
#pragma once

#include <string>

#include <Eigen/Core>

#include "core/mesh_topology.h"
#include "mesh/landmarks.h"

namespace ento3d {

struct MeshMeasurements {
  std::string source;
  MeshTopology topology;
  Eigen::Vector3d bbox_min = Eigen::Vector3d::Zero();
  Eigen::Vector3d bbox_max = Eigen::Vector3d::Zero();
  // Principal axes (columns, unit, by decreasing extent) of the surface and
  // the mesh's extent along each, in mm.
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();
  Eigen::Vector3d axis_lengths = Eigen::Vector3d::Zero();
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  double area_mm2 = 0.0;
  bool has_volume = false;  // false for an open or inconsistent mesh
  double volume_mm3 = 0.0;
  std::string volume_note;  // why there is no volume, or "closed"
  LandmarkSet landmarks;

  std::string Table() const;
  std::string Json() const;  // pretty-printed
};

// Throws Error naming `source` for an empty, malformed or non-manifold mesh
// (edges shared by three or more faces: area and volume are meaningless).
MeshMeasurements MeasureMesh(const TriangleMesh& mesh,
                             const std::string& source = "the mesh");

// Fills `measurements->landmarks` with `landmarks` and the distances.
void AddLandmarkDistances(const LandmarkSet& landmarks,
                          MeshMeasurements* measurements);

}  // namespace ento3d
