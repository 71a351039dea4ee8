// A procedural, seeded insect-like specimen: a segmented body of ellipsoids
// (head with eyes, thorax, grooved abdomen), six legs and two antennae as thin
// tapered tubes, and two translucent veined wings. Millimetres, centred on
// the world origin (the rig's centre of rotation), body axis along world x
// (head toward +x), world z up (the pan axis).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/point_cloud.h"
#include "synth/truth_io.h"

namespace ento3d {

enum class TextureStrength {
  kNormal,  // several noise scales, spots and bristle-like streaks
  kWeak,    // faint low-frequency noise only: a hard case for stereo
};

struct SpecimenOptions {
  // Seeds the proportions, leg and wing poses and the texture.
  uint32_t seed = 1;
  // Length of the body (head front to abdomen tip), without antennae.
  double body_length_mm = 15.0;
  // Leg radius at the body and at the tarsus tip (legs taper in between).
  double leg_base_radius_mm = 0.14;
  double leg_tip_radius_mm = 0.05;
  // Antenna radius at the head and at the tip.
  double antenna_base_radius_mm = 0.08;
  double antenna_tip_radius_mm = 0.05;
  // Whether the two wings are present.
  bool wings = true;
  // Opacity of the wing membrane and of its veins (0 clear, 1 opaque).
  double wing_opacity = 0.3;
  double vein_opacity = 0.9;
  // Thickness of the wing membrane: each wing is a closed slab, so that
  // the true surface is watertight and has a volume.
  double wing_thickness_mm = 0.02;
  // Texture richness of body, legs and antennae.
  TextureStrength texture = TextureStrength::kNormal;
  // Adds specular (Blinn-Phong) highlights to body, legs and antennae.
  bool glossy = false;
  // Largest distance between the mesh and the ideal smooth shapes; the
  // renderer casts rays against the mesh, so this only sets smoothness.
  double tessellation_tolerance_mm = 0.002;

  bool Check(std::string* error) const;
};

// One part instance (the head, one leg, one wing...): its surface and what
// the shader needs to colour it.
struct SpecimenPrimitive {
  std::string name;  // "head", "leg_l1", "wing_r", ...
  SpecimenPart part = SpecimenPart::kBody;
  TriangleMesh mesh;  // with vertex normals
  // Linear RGB albedo in [0, 1] before texture.
  Eigen::Vector3f base_color = Eigen::Vector3f::Constant(0.5f);
  // Direction of the bristle-like streaks (the part's long axis).
  Eigen::Vector3f streak_axis = Eigen::Vector3f::UnitX();
  uint32_t texture_seed = 0;
  // Wings only: base point, unit length and width directions, length and
  // maximal half width, to find vein coordinates of a surface point.
  Eigen::Vector3f wing_origin = Eigen::Vector3f::Zero();
  Eigen::Vector3f wing_u = Eigen::Vector3f::UnitX();
  Eigen::Vector3f wing_v = Eigen::Vector3f::UnitY();
  float wing_length = 0;
  float wing_half_width = 0;
};

struct Specimen {
  SpecimenOptions options;
  std::vector<SpecimenPrimitive> primitives;

  // All primitives in one mesh, face_labels = SpecimenPart (truth/mesh.ply).
  TriangleMesh Mesh() const;
  size_t NumTriangles() const;
  // Radius of the smallest origin-centred sphere holding the specimen.
  double BoundingRadius() const;
};

// Throws OptionError when options.Check() fails.
Specimen MakeSpecimen(const SpecimenOptions& options);

// The wing's half width at fraction s of its length, as a fraction of the
// maximal half width (shared by the mesh and the vein shader).
double WingHalfWidthProfile(double s);
double WingCentreProfile(double s);

}  // namespace ento3d
