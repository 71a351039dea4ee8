// glTF 2.0 binary (.glb) written by the project: one mesh, one primitive
// with POSITION, NORMAL, COLOR_0 (normalised unsigned bytes) and uint32
// indices; a JSON chunk and a BIN chunk. Positions are in millimetres (the
// asset's extras say so; glTF viewers that assume metres see it 1000x big).
#pragma once

#include <filesystem>
#include <string>

#include "core/point_cloud.h"

namespace ento3d {

// Size in bytes of the .glb WriteGlb would write for this many vertices and
// faces, with or without normals and colours (JSON chunk estimated).
size_t GlbSizeBytes(size_t vertices, size_t faces, bool normals, bool colors);

// Written atomically. `generator` goes to asset.generator. Throws Error for
// an empty or inconsistent mesh.
void WriteGlb(const std::filesystem::path& path, const TriangleMesh& mesh,
              const std::string& generator = "ento3d");

// Parses a .glb as WriteGlb writes it (and as the glTF spec allows for one
// triangle primitive): checks the header, chunk lengths and types, the
// accessors' bounds against the buffer views. Throws FormatError naming the
// file and what is wrong.
TriangleMesh ReadGlb(const std::filesystem::path& path);

}  // namespace ento3d
