// Mesh files besides PLY (core/ply_io.h): Wavefront OBJ with an MTL and
// vertex colours ("v x y z r g b", the common extension MeshLab and Blender
// read) and binary STL. Millimetres throughout. Writes are atomic.
#pragma once

#include <filesystem>

#include "core/point_cloud.h"

namespace ento3d {

// Writes path (.obj) and the .mtl beside it (same stem).
void WriteObjMesh(const std::filesystem::path& path, const TriangleMesh& mesh);
// Reads v (with optional colours in 0-1), vn and f (triangles; polygons are
// fanned; "i/j/k" forms and negative indices accepted). Throws FormatError
// naming the file and line.
TriangleMesh ReadObjMesh(const std::filesystem::path& path);

// Binary STL: per-face normals, no colours, vertices not shared.
void WriteStlMesh(const std::filesystem::path& path, const TriangleMesh& mesh);
// Reads binary STL and merges identical vertices. Throws FormatError when
// the size disagrees with the face count.
TriangleMesh ReadStlMesh(const std::filesystem::path& path);

// Reads a mesh by extension: .ply, .obj, .stl, .glb. Throws FormatError for
// another extension.
TriangleMesh ReadMeshFile(const std::filesystem::path& path);

}  // namespace ento3d
