// PLY files (Stanford polygon format), ASCII and binary, for point clouds and
// triangle meshes. Reads x, y, z (float or double), nx, ny, nz, red, green,
// blue (or diffuse_*), label, and faces as a vertex_indices list (triangles;
// larger polygons are fanned). Unknown properties and elements are skipped.
#pragma once

#include <filesystem>

#include "core/point_cloud.h"

namespace ento3d {

enum class PlyFormat { kBinaryLittleEndian, kAscii };

// Throws FileError (unreadable) or FormatError (bad header, short body, an
// index out of range, a non-triangle face list) naming the file.
PointCloud ReadPlyPointCloud(const std::filesystem::path& path);
TriangleMesh ReadPlyMesh(const std::filesystem::path& path);

// Written atomically; attributes that are present are written.
void WritePlyPointCloud(const std::filesystem::path& path,
                        const PointCloud& cloud,
                        PlyFormat format = PlyFormat::kBinaryLittleEndian);
void WritePlyMesh(const std::filesystem::path& path, const TriangleMesh& mesh,
                  PlyFormat format = PlyFormat::kBinaryLittleEndian);

}  // namespace ento3d
