// A synthetic hand-held sequence for uncalibrated SfM: the specimen standing
// on a textured, hilly ground strewn with pebbles, photographed by a camera
// that circles it on a wavy path with hand-held jitter. Unlike the rig's
// views (a specimen on a plain card), every image is textured edge to edge
// and the scene has depth everywhere, as a hand-held or drone sequence has.
// Millimetres, world z up, the specimen at the origin.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/camera.h"
#include "core/rigid3.h"
#include "synth/scene_specimen.h"

namespace ento3d {

struct SequenceSceneOptions {
  // Seeds the specimen, the ground's relief and texture, the pebbles and
  // the jitter.
  uint32_t seed = 1;
  // Half side of the square of ground: large enough that the images' top
  // rows (the far side of the orbit) still see ground, not the background.
  double ground_half_size_mm = 220.0;
  // Grid step of the ground mesh.
  double ground_step_mm = 2.0;
  // Height of the ground's hills (zero for a flat ground) and their size.
  double relief_mm = 6.0;
  double relief_wavelength_mm = 40.0;
  // Pebbles (ellipsoids) scattered around the specimen.
  int pebbles = 30;
  SpecimenOptions specimen;

  bool Check(std::string* error) const;
};

// How the camera moves: around the specimen (a hand-held walk around it) or
// over it (a drone's survey).
enum class CameraPathKind {
  kOrbit,       // circles the specimen, looking at it
  kOverflight,  // parallel strips over the ground, looking down
};

// "orbit" / "overflight"; ParseCameraPathKind throws OptionError.
std::string CameraPathKindName(CameraPathKind kind);
CameraPathKind ParseCameraPathKind(const std::string& name);

struct CameraPathOptions {
  CameraPathKind kind = CameraPathKind::kOrbit;
  int images = 120;
  int width = 640;
  int height = 480;
  // Focal length in pixels; 0 takes 1.1 x width (about 49 degrees across,
  // a phone's main camera).
  double focal_px = 0.0;
  // Orbit: horizontal distance from the specimen. Both paths: mean height
  // above the specimen.
  double orbit_radius_mm = 90.0;
  double height_mm = 60.0;
  // The height goes up and down by this much, `height_waves` times a turn
  // (an orbit) or over the whole flight (an over-flight).
  double height_wave_mm = 15.0;
  int height_waves = 2;
  // Orbit: full turns the path makes (1 = once around).
  double turns = 1.0;
  // Over-flight: `strips` parallel passes along world x, each
  // strip_length_mm long, strip_spacing_mm apart along y, centred over the
  // specimen and flown back and forth (the images split evenly between
  // them, in flight order). The camera keeps one heading, as a gimbal does:
  // looking down, pitched toward +x by pitch_deg from the nadir (an oblique
  // view, which lets self-calibration tell focal length from height over
  // nearly flat ground). Consecutive strips overlap where they meet.
  double strip_length_mm = 160.0;
  int strips = 2;
  double strip_spacing_mm = 25.0;
  double pitch_deg = 25.0;
  // Hand-held jitter: random rotation (degrees, per axis) and position
  // (mm, per axis) of each shot around the smooth path.
  double jitter_deg = 1.5;
  double jitter_mm = 2.0;
  uint32_t seed = 1;

  bool Check(std::string* error) const;
};

// The specimen with the ground and pebbles added as primitives (kBody:
// opaque and textured). Throws OptionError when options.Check() fails.
Specimen MakeSequenceScene(const SequenceSceneOptions& options);

// The camera (PINHOLE, principal point at the centre) and one pose per
// image along the path: an orbit's look at the specimen, an over-flight's
// look down at the ground around it. Throws OptionError
// when options.Check() fails.
Camera MakePathCamera(const CameraPathOptions& options);
std::vector<Rigid3> MakeCameraPath(const CameraPathOptions& options);

}  // namespace ento3d
