// Whether a mesh is a closed, consistently oriented surface, and its area
// and volume: edges used by exactly one face (boundary), by more than two
// (non-manifold) or twice in the same direction (flipped neighbours), and
// the connected components.
#pragma once

#include <cstddef>

#include "core/point_cloud.h"

namespace ento3d {

struct MeshTopology {
  size_t num_vertices = 0;         // after merging duplicates
  size_t num_faces = 0;            // all faces
  size_t degenerate_faces = 0;     // faces repeating a vertex (skipped)
  size_t num_edges = 0;            // distinct undirected edges
  size_t boundary_edges = 0;       // used by one face
  size_t nonmanifold_edges = 0;    // used by three or more faces
  size_t inconsistent_edges = 0;   // two faces traversing it the same way
  size_t components = 0;           // face-connected components
  bool watertight = false;         // no boundary, non-manifold or
                                   // inconsistent edge, at least one face
  double area_mm2 = 0.0;           // surface area
  double signed_volume_mm3 = 0.0;  // sum of signed tetrahedra; only a volume
                                   // when watertight (then > 0 if outward)
};

// Vertices at exactly the same position are merged first when
// `merge_duplicate_vertices` (meshes written as triangle soups).
MeshTopology AnalyzeTopology(const TriangleMesh& mesh,
                             bool merge_duplicate_vertices = true);

}  // namespace ento3d
