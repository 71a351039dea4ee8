// `ento3d synth`: renders a synthetic specimen from the rig's views into a
// specimen folder (docs/design.md) with its ground truth:
//   rig.yaml               the nominal rig (the analytic priors)
//   acquisition.json       one record per slice (view, tilt, pan, slice,
//                          rail_mm, file, time), the rail step and the
//                          focus distance
//   raw/NAME_sKK.png       focus slices (slices > 1), or
//   images/NAME.png        the images themselves (slices = 1)
//   masks/NAME.png         true masks, only with with_masks
//   truth/poses.json       true camera and cam_from_world (reference slice)
//   truth/rig_true.yaml    the true (perturbed) rig
//   truth/mesh.ply         the exact surface, mm, face property label;
//                          every part a closed surface (wings: thin slabs)
//   truth/measures.json    its area and volume, per part and in all
//   truth/depth/NAME.pfm   depth along the optical axis, mm, 0 background
//   truth/masks/NAME.png   255 specimen (wings included), 0 background
//   truth/labels/NAME.png  SpecimenPart per pixel
//   truth/images/NAME.png  all-in-focus image, noise-free
//   truth/synth.json       the settings the folder was made with
//   report/contact_sheet.png, report/focus_stack.png  with contact_sheet
// NAME is the rig view's name ("t0_p00").
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>

#include "synth/focus_sweep.h"
#include "synth/render_defocus.h"
#include "synth/render_sensor.h"
#include "synth/render_view.h"
#include "synth/scene_rig.h"
#include "synth/scene_specimen.h"

namespace ento3d {

struct SynthOptions {
  // Views, image size, distance and focus slices of the nominal rig.
  SynthRigOptions rig;
  // Scale of the true rig's deviation from the nominal one (0: none, 1: the
  // RigPerturbation defaults, about 1 degree and 1 mm).
  double perturb = 0.0;
  RigPerturbation perturbation;
  // Seeds the specimen's shape and texture, the perturbation and the noise.
  uint32_t seed = 1;
  // The specimen; its `seed` is replaced by `seed` above.
  SpecimenOptions specimen;
  RenderOptions render;
  // Lens aperture and focal length for the slices' defocus; the focus
  // distance is set by the focus sweep (PlanFocusSweep: slices and rail step
  // from `rig`).
  DefocusOptions defocus;
  SensorOptions sensor;
  // Also copy the true masks into masks/ (to test later steps alone).
  bool with_masks = false;
  // Write report/contact_sheet.png and report/focus_stack.png.
  bool contact_sheet = false;
  // Write into a folder that is not empty (files of the same name are
  // replaced atomically; nothing else is removed).
  bool force = false;

  bool Check(std::string* error) const;
};

struct SynthSummary {
  int views = 0;
  int slices = 0;
  int width = 0;
  int height = 0;
  size_t triangles = 0;
  size_t files_written = 0;
  long rays = 0;
  double ground_pixel_mm = 0;    // at the rotation centre
  double focus_distance_mm = 0;  // camera to focal plane (slices > 1)
  double rail_step_mm = 0;
  // Largest distance of a specimen point to its nearest focal plane.
  double worst_defocus_mm = 0;
  // Depth range around the focal plane blurred by at most 1 pixel.
  double depth_of_field_mm = 0;
  double scene_seconds = 0;    // specimen and BVHs
  double render_seconds = 0;   // ray casting, all views and slices
  double defocus_seconds = 0;  // thin-lens blur of the slices
  double finish_seconds = 0;   // vignetting, noise and 8-bit conversion
  double write_seconds = 0;    // encoding and writing files
  double total_seconds = 0;
  bool with_masks = false;
  bool contact_sheet = false;
  std::filesystem::path folder;

  double SecondsPerView() const { return views ? total_seconds / views : 0; }
  // A few lines for a person: what was made, how long it took, where it is.
  std::string Report() const;
};

// Renders the folder. Throws OptionError for bad options, FileError when
// `folder` is a file or a non-empty folder (unless options.force) or a write
// fails. Reports progress per view on stderr.
SynthSummary WriteSyntheticSpecimen(const SynthOptions& options,
                                    const std::filesystem::path& folder);

// Creates `folder`, or checks that it is empty (unless `force`). Throws
// FileError when it is a file, not empty, or cannot be created. Shared by
// the synthetic folder writers.
void PrepareOutputFolder(const std::filesystem::path& folder, bool force);

}  // namespace ento3d
