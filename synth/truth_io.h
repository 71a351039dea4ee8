// The ground truth of a synthetic specimen folder, as written by
// `ento3d synth` under truth/ and read by `ento3d eval`:
//   truth/poses.json   the true camera and every view's true cam_from_world
//   truth/rig_true.yaml the true (perturbed) rig; rig.yaml holds the nominal
//   one truth/mesh.ply     the exact surface, millimetres, face property
//   `label` truth/depth/NAME.pfm, truth/masks/NAME.png, truth/labels/NAME.png,
//   truth/images/NAME.png (all-in-focus, when focus slices were rendered)
#pragma once

#include <filesystem>

#include "core/reconstruction.h"

namespace ento3d {

// Part labels of the synthetic specimen (mesh face labels, label images).
enum class SpecimenPart : int {
  kBackground = 0,
  kBody = 1,
  kLeg = 2,
  kAntenna = 3,
  kWing = 4,
};
const char* SpecimenPartName(SpecimenPart part);
// Legs, antennae and wings: the parts the reference paper lost.
inline bool IsThinPart(SpecimenPart part) {
  return part == SpecimenPart::kLeg || part == SpecimenPart::kAntenna ||
         part == SpecimenPart::kWing;
}

// Writes the cameras and poses of `truth` (points are not written) as JSON:
// {"units": "mm", "cameras": [{"camera_id", "model", "width", "height",
// "params"}], "images": [{"image_id", "name", "camera_id", "qvec": [w, x, y,
// z], "tvec": [x, y, z]}]}. Atomic.
void WritePosesJson(const std::filesystem::path& path,
                    const Reconstruction& truth);
// Reads it back; throws FileError / FormatError naming the file and field.
Reconstruction ReadPosesJson(const std::filesystem::path& path);

}  // namespace ento3d
