// glTF 2.0 binary (.glb) written by the project: one mesh, one primitive
// with POSITION, NORMAL, COLOR_0 (normalised unsigned bytes) and uint32
// indices; a JSON chunk and a BIN chunk. Positions are in millimetres (the
// asset's extras say so) and the node scales them by 0.001 into glTF's
// metres, so viewers show the specimen at its true size.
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
// file and what is wrong. Returns millimetres: a file that does not say its
// vertices are in mm is taken as glTF metres times its first node's scale.
TriangleMesh ReadGlb(const std::filesystem::path& path);

}  // namespace ento3d
