// Topology of a triangle mesh from its index lists alone (no CGAL): edge
// manifoldness, borders, orientation consistency, components, and the
// quantities that need them (closed-ness, enclosed volume, vertex normals).
#pragma once

#include <string>
#include <vector>

#include "core/point_cloud.h"

namespace ento3d {

struct MeshTopology {
  size_t vertices = 0;
  size_t faces = 0;
  size_t edges = 0;
  size_t border_edges = 0;           // used by one face
  size_t non_manifold_edges = 0;     // used by three or more faces
  size_t inconsistent_edges = 0;     // two faces traverse it the same way
  size_t degenerate_faces = 0;       // repeated index
  size_t non_manifold_vertices = 0;  // faces around it form several fans
  size_t components = 0;             // face-connected components
  size_t unused_vertices = 0;

  bool IsManifold() const {
    return non_manifold_edges == 0 && non_manifold_vertices == 0 &&
           degenerate_faces == 0;
  }
  // Closed, manifold and consistently oriented: it encloses a volume.
  bool IsWatertight() const {
    return faces > 0 && IsManifold() && border_edges == 0 &&
           inconsistent_edges == 0;
  }
  std::string Report() const;
};

// With `weld_identical_vertices`, vertices at exactly the same position are
// merged first (for meshes written as triangle soups, e.g. STL).
MeshTopology AnalyzeTopology(const TriangleMesh& mesh,
                             bool weld_identical_vertices = false);

// Per vertex, the index of the first vertex at exactly the same position
// (itself where it is the first).
std::vector<int> FirstVertexAtSamePosition(const TriangleMesh& mesh);

// A copy in which vertices at exactly the same position are one vertex (the
// first one's attributes kept) and unused vertices are dropped.
TriangleMesh WeldIdenticalVertices(const TriangleMesh& mesh);

// Signed volume by the divergence theorem (positive for outward faces).
// Meaningful only for a watertight mesh.
double SignedVolume(const TriangleMesh& mesh);

// Area-weighted vertex normals from the faces (unit, or zero where a vertex
// has no face).
std::vector<Eigen::Vector3f> ComputeVertexNormals(const TriangleMesh& mesh);

// Drops vertices no face uses (and their attributes), renumbering faces.
void RemoveUnusedVertices(TriangleMesh* mesh);

// Throws Error naming `source` when an index is out of range, an attribute
// length is off or a coordinate is not finite.
void RequireValidMesh(const TriangleMesh& mesh, const std::string& source);

}  // namespace ento3d
