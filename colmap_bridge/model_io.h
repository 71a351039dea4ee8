// COLMAP sparse models (cameras, images, points3D) in COLMAP 3.8's text and
// binary formats, read into and written from core's Reconstruction.
//
// Round trips are exact: binary read-then-write reproduces the bytes (for
// files whose records are in id order, as we write them), and text keeps
// every double at full precision (shortest round-trip form). Quaternions are
// kept as stored, never renormalised.
//
// Readers throw FileError when a file is missing and FormatError naming the
// file and the record for truncated files, impossible counts, unknown camera
// models, dangling ids and image names that leave the images folder.
#pragma once

#include <filesystem>
#include <string>

#include "core/reconstruction.h"

namespace ento3d {

enum class ModelFormat { kText, kBinary };

// "TXT" / "BIN", as colmap's --output_type spells them.
std::string ModelFormatName(ModelFormat format);

// True when the folder holds a complete model in either format.
bool IsModelFolder(const std::filesystem::path& folder);

// Binary when cameras.bin, images.bin and points3D.bin are all there
// (COLMAP's own preference), else text when all three .txt files are; throws
// FileError naming the folder and what is missing otherwise.
ModelFormat DetectModelFormat(const std::filesystem::path& folder);

// Reads the model in whichever format the folder holds.
Reconstruction ReadModel(const std::filesystem::path& folder);
Reconstruction ReadModel(const std::filesystem::path& folder,
                         ModelFormat format);

// Writes the three files, each atomically; creates the folder. Throws Error
// before writing anything when the reconstruction is inconsistent, a camera
// is invalid or an image name is unsafe (or, for text, has whitespace).
void WriteModel(const std::filesystem::path& folder,
                const Reconstruction& reconstruction, ModelFormat format);

}  // namespace ento3d
