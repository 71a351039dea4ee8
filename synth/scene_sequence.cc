#include "synth/scene_sequence.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

#include "core/error.h"
#include "synth/scene_noise.h"
#include "synth/scene_shapes.h"

namespace ento3d {
namespace {

constexpr double kPi = 3.14159265358979323846;

bool Fail(std::string* error, const std::string& message) {
  if (error) *error = message;
  return false;
}

// Uniform numbers from the seed and a counter (the same on every platform).
class SeededUniform {
 public:
  SeededUniform(uint32_t seed, uint32_t stream)
      : seed_(seed), stream_(stream) {}
  double operator()(double a, double b) {
    return a + (b - a) * HashToUnit(HashU32(seed_, stream_, counter_++));
  }

 private:
  uint32_t seed_, stream_;
  uint32_t counter_ = 0;
};

// Ground height at (x, y): flat under the specimen (so it stands on it),
// rising into hills beyond `flat_radius`.
struct GroundShape {
  double base_z = 0;
  double flat_radius = 0;
  double relief = 0;
  double wavelength = 1;
  uint32_t seed = 0;

  double Height(double x, double y) const {
    const double r = std::hypot(x, y);
    const float ramp = SmoothStep(static_cast<float>(flat_radius),
                                  static_cast<float>(flat_radius + 25.0),
                                  static_cast<float>(r));
    const float hills = FractalNoise3(
        Eigen::Vector3f(static_cast<float>(x), static_cast<float>(y), 0.0f),
        static_cast<float>(wavelength), 3, 0.0f, seed);
    return base_z + relief * ramp * (0.5 + 0.5 * hills);
  }
};

TriangleMesh MakeGroundMesh(const GroundShape& shape, double half_size,
                            double step) {
  const int n = static_cast<int>(std::ceil(2 * half_size / step)) + 1;
  TriangleMesh mesh;
  mesh.vertices.reserve(static_cast<size_t>(n) * n);
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      const double x = -half_size + i * step;
      const double y = -half_size + j * step;
      mesh.vertices.emplace_back(static_cast<float>(x), static_cast<float>(y),
                                 static_cast<float>(shape.Height(x, y)));
    }
  }
  // Counter-clockwise seen from above: the ground faces up.
  for (int j = 0; j + 1 < n; ++j) {
    for (int i = 0; i + 1 < n; ++i) {
      const int a = j * n + i, b = a + 1, c = a + n + 1, d = a + n;
      mesh.faces.emplace_back(a, b, c);
      mesh.faces.emplace_back(a, c, d);
    }
  }
  ComputeVertexNormals(&mesh);
  return mesh;
}

SpecimenPrimitive MakeScenePrimitive(const std::string& name, TriangleMesh mesh,
                                     const Eigen::Vector3f& color,
                                     uint32_t texture_seed) {
  SpecimenPrimitive p;
  p.name = name;
  p.part = SpecimenPart::kBody;
  p.mesh = std::move(mesh);
  p.base_color = color;
  p.texture_seed = texture_seed;
  return p;
}

Eigen::Matrix3d SmallRotation(SeededUniform* uniform, double degrees) {
  const double r = degrees * kPi / 180.0;
  const Eigen::Vector3d v((*uniform)(-r, r), (*uniform)(-r, r),
                          (*uniform)(-r, r));
  const double angle = v.norm();
  if (angle == 0) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(angle, v / angle).toRotationMatrix();
}

}  // namespace

bool SequenceSceneOptions::Check(std::string* error) const {
  if (!(ground_step_mm >= 0.2 && ground_step_mm <= 50)) {
    return Fail(error, StrCat("ground_step_mm = ", ground_step_mm,
                              ": must lie in [0.2, 50]"));
  }
  if (!(ground_half_size_mm >= 10 * ground_step_mm &&
        ground_half_size_mm <= 2000)) {
    return Fail(error, StrCat("ground_half_size_mm = ", ground_half_size_mm,
                              ": must lie in [10 x ground_step_mm, 2000]"));
  }
  if (!(relief_mm >= 0 && relief_mm <= 100) ||
      !(relief_wavelength_mm >= 1 && relief_wavelength_mm <= 1000)) {
    return Fail(error,
                StrCat("relief ", relief_mm, " mm over ", relief_wavelength_mm,
                       " mm: need [0, 100] mm over [1, 1000] mm"));
  }
  if (pebbles < 0 || pebbles > 40) {
    return Fail(error, StrCat("pebbles = ", pebbles, ": must lie in [0, 40]"));
  }
  return specimen.Check(error);
}

bool CameraPathOptions::Check(std::string* error) const {
  if (images < 2 || images > 10000) {
    return Fail(error, StrCat("images = ", images, ": must lie in [2, 10000]"));
  }
  if (width < 16 || height < 16 || width > 8192 || height > 8192) {
    return Fail(error, StrCat("image size ", width, "x", height,
                              ": width and height must lie in [16, 8192]"));
  }
  if (!(focal_px >= 0 && focal_px <= 100000)) {
    return Fail(error, StrCat("focal_px = ", focal_px,
                              ": must lie in [0, 100000] (0: 1.1 x width)"));
  }
  if (!(orbit_radius_mm >= 10 && orbit_radius_mm <= 2000) ||
      !(height_mm >= 0 && height_mm <= 2000) ||
      !(height_wave_mm >= 0 && height_wave_mm < height_mm + 1e-9) ||
      height_waves < 0) {
    return Fail(
        error, StrCat("path radius ", orbit_radius_mm, " mm, height ",
                      height_mm, " +- ", height_wave_mm, " mm x ", height_waves,
                      ": need a radius in [10, 2000], a height in "
                      "[0, 2000], a wave no larger than the height"));
  }
  if (!(turns > 0 && turns <= 10)) {
    return Fail(error, StrCat("turns = ", turns, ": must lie in (0, 10]"));
  }
  if (kind == CameraPathKind::kOverflight &&
      (!(strip_length_mm > 0 && strip_length_mm <= 10000) || strips < 1 ||
       strips > images ||
       !(strip_spacing_mm >= 0 && strip_spacing_mm <= 2000) ||
       !(pitch_deg >= 0 && pitch_deg <= 60))) {
    return Fail(
        error,
        StrCat("over-flight of ", strips, " strips of ", strip_length_mm,
               " mm, ", strip_spacing_mm, " mm apart, pitched ", pitch_deg,
               " deg: need 1 to `images` strips, a length in (0, "
               "10000], a spacing in [0, 2000] and a pitch in [0, 60]"));
  }
  if (!(jitter_deg >= 0 && jitter_deg <= 20) ||
      !(jitter_mm >= 0 && jitter_mm <= orbit_radius_mm / 4)) {
    return Fail(error, StrCat("jitter ", jitter_deg, " deg, ", jitter_mm,
                              " mm: need [0, 20] deg and [0, radius / 4] mm"));
  }
  return true;
}

Specimen MakeSequenceScene(const SequenceSceneOptions& options) {
  std::string error;
  if (!options.Check(&error)) throw OptionError("sequence scene: " + error);
  SpecimenOptions specimen_options = options.specimen;
  specimen_options.seed = options.seed;
  Specimen scene = MakeSpecimen(specimen_options);

  float lowest = 0;
  for (const SpecimenPrimitive& p : scene.primitives)
    for (const Eigen::Vector3f& v : p.mesh.vertices)
      lowest = std::min(lowest, v.z());
  GroundShape ground;
  ground.base_z = lowest - 0.01;  // the tarsi touch the ground
  ground.flat_radius = scene.BoundingRadius();
  ground.relief = options.relief_mm;
  ground.wavelength = options.relief_wavelength_mm;
  ground.seed = HashU32(options.seed, 0x9e0u);
  scene.primitives.push_back(
      MakeScenePrimitive("ground",
                         MakeGroundMesh(ground, options.ground_half_size_mm,
                                        options.ground_step_mm),
                         {0.62f, 0.50f, 0.34f}, HashU32(options.seed, 0x9e1u)));

  SeededUniform uniform(options.seed, 0x9eb);
  const double inner = ground.flat_radius + 4.0;
  const double outer =
      std::max(inner + 10.0, 0.6 * options.ground_half_size_mm);
  for (int i = 0; i < options.pebbles; ++i) {
    const double angle = uniform(0, 2 * kPi);
    const double r = std::sqrt(uniform(inner * inner, outer * outer));
    const Eigen::Vector3d radii(uniform(2.0, 7.0), uniform(2.0, 6.0),
                                uniform(1.2, 3.5));
    const double x = r * std::cos(angle), y = r * std::sin(angle);
    const Eigen::Vector3d centre(x, y, ground.Height(x, y) + 0.5 * radii.z());
    const Eigen::Matrix3d rotation =
        Eigen::AngleAxisd(uniform(0, kPi), Eigen::Vector3d::UnitZ())
            .toRotationMatrix();
    const float grey = static_cast<float>(uniform(0.3, 0.7));
    const Eigen::Vector3f tint(static_cast<float>(uniform(0.85, 1.15)), 1.0f,
                               static_cast<float>(uniform(0.8, 1.1)));
    scene.primitives.push_back(MakeScenePrimitive(
        StrCat("pebble_", i), MakeEllipsoidMesh(centre, rotation, radii, 0.02),
        (grey * tint).cwiseMin(1.0f), HashU32(options.seed, 0x9e2u, i)));
  }
  return scene;
}

Camera MakePathCamera(const CameraPathOptions& options) {
  std::string error;
  if (!options.Check(&error)) throw OptionError("camera path: " + error);
  const double focal =
      options.focal_px > 0 ? options.focal_px : 1.1 * options.width;
  Camera camera = Camera::FromFocalLength(CameraModelId::kPinhole, focal,
                                          options.width, options.height);
  camera.camera_id = 1;
  return camera;
}

std::string CameraPathKindName(CameraPathKind kind) {
  return kind == CameraPathKind::kOverflight ? "overflight" : "orbit";
}

CameraPathKind ParseCameraPathKind(const std::string& name) {
  if (name == "orbit") return CameraPathKind::kOrbit;
  if (name == "overflight") return CameraPathKind::kOverflight;
  throw OptionError("camera path '" + name + "': use orbit or overflight");
}

namespace {

// The pose of a camera at `centre` whose optical axis is `forward` and whose
// image x axis is `right` (both unit, orthogonal), turned by the hand-held
// jitter.
Rigid3 JitteredPose(const Eigen::Vector3d& centre,
                    const Eigen::Vector3d& forward,
                    const Eigen::Vector3d& right, double jitter_deg,
                    SeededUniform* uniform) {
  // Camera x right, y down, z forward.
  Eigen::Matrix3d world_from_cam;
  world_from_cam << right, forward.cross(right), forward;
  world_from_cam = world_from_cam * SmallRotation(uniform, jitter_deg);
  const Eigen::Matrix3d cam_from_world = world_from_cam.transpose();
  return Rigid3(Eigen::Quaterniond(cam_from_world), -(cam_from_world * centre));
}

std::vector<Rigid3> OrbitPath(const CameraPathOptions& options) {
  SeededUniform uniform(options.seed, 0xca3);
  std::vector<Rigid3> poses;
  poses.reserve(options.images);
  for (int i = 0; i < options.images; ++i) {
    const double angle = 2 * kPi * options.turns * i / options.images;
    const Eigen::Vector3d jitter(uniform(-1, 1), uniform(-1, 1),
                                 uniform(-1, 1));
    const Eigen::Vector3d centre =
        Eigen::Vector3d(
            options.orbit_radius_mm * std::cos(angle),
            options.orbit_radius_mm * std::sin(angle),
            options.height_mm + options.height_wave_mm *
                                    std::sin(options.height_waves * angle)) +
        options.jitter_mm * jitter;
    // World z is up; the camera looks at the specimen, level.
    const Eigen::Vector3d forward = (-centre).normalized();
    const Eigen::Vector3d right =
        forward.cross(Eigen::Vector3d::UnitZ()).normalized();
    poses.push_back(
        JitteredPose(centre, forward, right, options.jitter_deg, &uniform));
  }
  return poses;
}

std::vector<Rigid3> OverflightPath(const CameraPathOptions& options) {
  SeededUniform uniform(options.seed, 0xca4);
  // One heading for the whole flight: pitched from straight down toward +x;
  // the image's top looks ahead, its x axis to the right of the heading.
  const double pitch = options.pitch_deg * kPi / 180.0;
  const Eigen::Vector3d forward(std::sin(pitch), 0.0, -std::cos(pitch));
  const Eigen::Vector3d right(0.0, -1.0, 0.0);
  std::vector<Rigid3> poses;
  poses.reserve(options.images);
  for (int i = 0; i < options.images; ++i) {
    // Images [first, next) fly strip s.
    const int s =
        static_cast<int>(int64_t(i) * options.strips / options.images);
    const int first = static_cast<int>(
        (int64_t(s) * options.images + options.strips - 1) / options.strips);
    const int next = static_cast<int>(
        (int64_t(s + 1) * options.images + options.strips - 1) /
        options.strips);
    const double along =
        next - first > 1 ? double(i - first) / (next - first - 1) : 0.5;
    // Even strips fly toward +x, odd ones back.
    const double u = s % 2 == 0 ? along : 1.0 - along;
    // Check() asks for at least 2 images.
    const double progress = double(i) / (options.images - 1);
    const Eigen::Vector3d jitter(uniform(-1, 1), uniform(-1, 1),
                                 uniform(-1, 1));
    const Eigen::Vector3d centre =
        Eigen::Vector3d(
            (u - 0.5) * options.strip_length_mm,
            (s - 0.5 * (options.strips - 1)) * options.strip_spacing_mm,
            options.height_mm +
                options.height_wave_mm *
                    std::sin(2 * kPi * options.height_waves * progress)) +
        options.jitter_mm * jitter;
    poses.push_back(
        JitteredPose(centre, forward, right, options.jitter_deg, &uniform));
  }
  return poses;
}

}  // namespace

std::vector<Rigid3> MakeCameraPath(const CameraPathOptions& options) {
  std::string error;
  if (!options.Check(&error)) throw OptionError("camera path: " + error);
  return options.kind == CameraPathKind::kOverflight ? OverflightPath(options)
                                                     : OrbitPath(options);
}

}  // namespace ento3d
