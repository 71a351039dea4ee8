#include "synth/scene_specimen.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

#include "core/error.h"
#include "synth/scene_noise.h"
#include "synth/scene_shapes.h"

namespace ento3d {
namespace {

bool Fail(std::string* error, const std::string& message) {
  if (error) *error = message;
  return false;
}

// Deterministic uniform numbers from the seed (independent of the standard
// library's distributions, which differ between implementations).
class Rng {
 public:
  explicit Rng(uint32_t seed) : seed_(seed) {}
  double Uniform(double a, double b) {
    return a + (b - a) * HashToUnit(HashU32(seed_, counter_++, 0xa11ce));
  }
  // x scaled by a factor within 1 +- fraction.
  double Jitter(double x, double fraction) {
    return x * Uniform(1.0 - fraction, 1.0 + fraction);
  }
  Eigen::Vector3d Vector(double amplitude) {
    return {Uniform(-amplitude, amplitude), Uniform(-amplitude, amplitude),
            Uniform(-amplitude, amplitude)};
  }

 private:
  uint32_t seed_;
  uint32_t counter_ = 0;
};

struct Ellipsoid {
  Eigen::Vector3d centre;
  Eigen::Vector3d radii;
};

SpecimenPrimitive MakePrimitive(const std::string& name, SpecimenPart part,
                                TriangleMesh mesh, const Eigen::Vector3f& color,
                                Rng* rng, uint32_t seed) {
  SpecimenPrimitive p;
  p.name = name;
  p.part = part;
  p.mesh = std::move(mesh);
  const float shade = static_cast<float>(rng->Uniform(0.9, 1.1));
  p.base_color = (color * shade).cwiseMin(1.0f);
  p.texture_seed = HashU32(seed, 0x7e47u);
  return p;
}

void AddLegs(const SpecimenOptions& o, const Ellipsoid& thorax, Rng* rng,
             Specimen* specimen) {
  const double sc = o.body_length_mm / 15.0;
  const double forward[3] = {1.6, 0.2, -1.8};  // front, middle, hind legs
  const double attach_x[3] = {0.55, 0.0, -0.55};
  const double rb = o.leg_base_radius_mm, rt = o.leg_tip_radius_mm;
  for (int side = 0; side < 2; ++side) {
    const double sy = side == 0 ? 1.0 : -1.0;  // left (+y) or right (-y)
    for (int i = 0; i < 3; ++i) {
      const double f = forward[i] * rng->Uniform(0.8, 1.2);
      std::vector<Eigen::Vector3d> p(5);
      p[0] = thorax.centre + Eigen::Vector3d(attach_x[i] * thorax.radii.x(),
                                             sy * 0.5 * thorax.radii.y(),
                                             -0.6 * thorax.radii.z());
      p[1] = p[0] + sc * Eigen::Vector3d(0.3 * f, sy * 0.7, -0.25);
      p[2] = p[1] + sc * Eigen::Vector3d(1.2 * f, sy * 2.6, 1.1) +
             rng->Vector(0.2 * sc);
      p[3] = p[2] + sc * Eigen::Vector3d(1.0 * f, sy * 1.5, -3.5) +
             rng->Vector(0.2 * sc);
      p[4] = p[3] + sc * Eigen::Vector3d(0.9 * f, sy * 1.3, -0.4) +
             rng->Vector(0.15 * sc);
      const std::vector<double> radii = {rb, 0.95 * rb, 0.8 * rb,
                                         rt + 0.4 * (rb - rt), rt};
      SpecimenPrimitive leg = MakePrimitive(
          std::string("leg_") + (side == 0 ? "l" : "r") + char('1' + i),
          SpecimenPart::kLeg,
          MakeTubeMesh(p, radii, o.tessellation_tolerance_mm),
          {0.30f, 0.20f, 0.11f}, rng, o.seed + 17 * (side * 3 + i + 1));
      leg.streak_axis = (p[3] - p[1]).normalized().cast<float>();
      specimen->primitives.push_back(std::move(leg));
    }
  }
}

void AddAntennae(const SpecimenOptions& o, const Ellipsoid& head, Rng* rng,
                 Specimen* specimen) {
  const double sc = o.body_length_mm / 15.0;
  for (int side = 0; side < 2; ++side) {
    const double sy = side == 0 ? 1.0 : -1.0;
    std::vector<Eigen::Vector3d> p;
    p.push_back(head.centre + Eigen::Vector3d(0.7 * head.radii.x(),
                                              sy * 0.35 * head.radii.y(),
                                              0.45 * head.radii.z()));
    const double rise = rng->Uniform(0.5, 0.9), spread = rng->Uniform(0.3, 0.6);
    for (int k = 1; k <= 6; ++k) {
      const double droop = 0.05 * k * k;  // curves down toward the tip
      p.push_back(p.back() +
                  sc * Eigen::Vector3d(0.85, sy * spread, rise - droop));
    }
    std::vector<double> radii;
    for (size_t k = 0; k < p.size(); ++k) {
      const double t = static_cast<double>(k) / (p.size() - 1);
      radii.push_back(o.antenna_base_radius_mm +
                      t * (o.antenna_tip_radius_mm - o.antenna_base_radius_mm));
    }
    SpecimenPrimitive antenna =
        MakePrimitive(std::string("antenna_") + (side == 0 ? "l" : "r"),
                      SpecimenPart::kAntenna,
                      MakeTubeMesh(p, radii, o.tessellation_tolerance_mm),
                      {0.24f, 0.16f, 0.09f}, rng, o.seed + 101 * (side + 1));
    antenna.streak_axis = (p.back() - p.front()).normalized().cast<float>();
    specimen->primitives.push_back(std::move(antenna));
  }
}

void AddWings(const SpecimenOptions& o, const Ellipsoid& thorax, Rng* rng,
              Specimen* specimen) {
  const double length = 0.55 * o.body_length_mm;
  const double half_width = 0.1 * o.body_length_mm;
  for (int side = 0; side < 2; ++side) {
    const double sy = side == 0 ? 1.0 : -1.0;
    const double yaw = rng->Uniform(15, 25) * M_PI / 180;
    const double elevation = rng->Uniform(5, 9) * M_PI / 180;
    const double roll = sy * rng->Uniform(5, 15) * M_PI / 180;
    const Eigen::Vector3d origin =
        thorax.centre + Eigen::Vector3d(-0.15 * thorax.radii.x(),
                                        sy * 0.3 * thorax.radii.y(),
                                        0.8 * thorax.radii.z());
    const Eigen::Vector3d u(-std::cos(yaw) * std::cos(elevation),
                            sy * std::sin(yaw) * std::cos(elevation),
                            std::sin(elevation));
    // Width direction: horizontal and outward, then rolled about u.
    Eigen::Vector3d v = Eigen::Vector3d::UnitZ().cross(u).normalized();
    if (v.y() * sy < 0) v = -v;
    v = Eigen::AngleAxisd(roll, u) * v;
    auto hw = [half_width](double s) {
      return half_width * WingHalfWidthProfile(s);
    };
    auto centre = [half_width](double s) {
      return half_width * WingCentreProfile(s);
    };
    SpecimenPrimitive wing = MakePrimitive(
        std::string("wing_") + (side == 0 ? "l" : "r"), SpecimenPart::kWing,
        MakeSlabMesh(origin, u, v, length, hw, centre, o.wing_thickness_mm, 64,
                     12),
        {0.86f, 0.86f, 0.80f}, rng, o.seed + 211 * (side + 1));
    wing.streak_axis = u.cast<float>();
    wing.wing_origin = origin.cast<float>();
    wing.wing_u = u.cast<float>();
    wing.wing_v = v.cast<float>();
    wing.wing_length = static_cast<float>(length);
    wing.wing_half_width = static_cast<float>(half_width);
    specimen->primitives.push_back(std::move(wing));
  }
}

}  // namespace

bool SpecimenOptions::Check(std::string* error) const {
  if (!(body_length_mm >= 1.0 && body_length_mm <= 100.0)) {
    return Fail(error, StrCat("specimen.body_length_mm = ", body_length_mm,
                              ": must lie in [1, 100]"));
  }
  const double max_radius = body_length_mm / 20.0;
  if (!(leg_tip_radius_mm > 0 && leg_tip_radius_mm <= leg_base_radius_mm &&
        leg_base_radius_mm <= max_radius)) {
    return Fail(error,
                StrCat("specimen.leg radii: need 0 < tip (", leg_tip_radius_mm,
                       ") <= base (", leg_base_radius_mm,
                       ") <= body length / 20 (", max_radius, ")"));
  }
  if (!(antenna_tip_radius_mm > 0 &&
        antenna_tip_radius_mm <= antenna_base_radius_mm &&
        antenna_base_radius_mm <= max_radius)) {
    return Fail(error, StrCat("specimen.antenna radii: need 0 < tip (",
                              antenna_tip_radius_mm, ") <= base (",
                              antenna_base_radius_mm, ") <= body length / 20 (",
                              max_radius, ")"));
  }
  if (!(wing_thickness_mm >= 0.001 && wing_thickness_mm <= 0.5)) {
    return Fail(error, StrCat("specimen.wing_thickness_mm = ",
                              wing_thickness_mm, ": must lie in [0.001, 0.5]"));
  }
  if (!(wing_opacity >= 0 && wing_opacity <= 1 && vein_opacity >= 0 &&
        vein_opacity <= 1)) {
    return Fail(error,
                StrCat("specimen.wing_opacity/vein_opacity = ", wing_opacity,
                       "/", vein_opacity, ": must lie in [0, 1]"));
  }
  if (!(tessellation_tolerance_mm > 0 && tessellation_tolerance_mm <= 0.1)) {
    return Fail(error,
                StrCat("specimen.tessellation_tolerance_mm = ",
                       tessellation_tolerance_mm, ": must lie in (0, 0.1]"));
  }
  return true;
}

double WingHalfWidthProfile(double s) {
  return std::pow(std::sin(M_PI * (0.06 + 0.9 * s)), 0.6);
}

double WingCentreProfile(double s) { return 0.25 * s * (1.0 - s); }

Specimen MakeSpecimen(const SpecimenOptions& options) {
  std::string error;
  if (!options.Check(&error)) throw OptionError(error);
  const double L = options.body_length_mm;
  const double tol = options.tessellation_tolerance_mm;
  Rng rng(HashU32(options.seed, 0x5eed));
  Specimen specimen;
  specimen.options = options;

  const Ellipsoid head{
      {0.40 * L, 0, 0.03 * L},
      {rng.Jitter(0.085 * L, 0.08), rng.Jitter(0.082 * L, 0.08),
       rng.Jitter(0.078 * L, 0.08)}};
  const Ellipsoid thorax{
      {0.19 * L, 0, 0.02 * L},
      {rng.Jitter(0.135 * L, 0.06), rng.Jitter(0.10 * L, 0.08),
       rng.Jitter(0.095 * L, 0.08)}};
  const Ellipsoid abdomen{
      {-0.19 * L, 0, 0},
      {rng.Jitter(0.28 * L, 0.05), rng.Jitter(0.115 * L, 0.08),
       rng.Jitter(0.105 * L, 0.08)}};
  const Eigen::Matrix3d identity = Eigen::Matrix3d::Identity();
  const int segments = 6;
  // Narrow grooves between abdominal segments.
  auto grooves = [segments](double s) {
    const double c = 0.5 + 0.5 * std::cos(M_PI * segments * (s + 1.0));
    return 1.0 - 0.05 * std::pow(c, 4);
  };
  const struct {
    const char* name;
    const Ellipsoid& shape;
    Eigen::Vector3f color;
    RadialProfile profile;
  } body_parts[] = {
      {"head", head, {0.36f, 0.22f, 0.12f}, nullptr},
      {"thorax", thorax, {0.42f, 0.28f, 0.15f}, nullptr},
      {"abdomen", abdomen, {0.50f, 0.34f, 0.17f}, grooves},
  };
  for (const auto& part : body_parts) {
    specimen.primitives.push_back(MakePrimitive(
        part.name, SpecimenPart::kBody,
        MakeEllipsoidMesh(part.shape.centre, identity, part.shape.radii, tol,
                          part.profile),
        part.color, &rng, options.seed + 7 * specimen.primitives.size()));
  }
  for (int side = 0; side < 2; ++side) {
    const double sy = side == 0 ? 1.0 : -1.0;
    const Eigen::Vector3d centre =
        head.centre + Eigen::Vector3d(0.3 * head.radii.x(),
                                      sy * 0.78 * head.radii.y(),
                                      0.2 * head.radii.z());
    const Eigen::Vector3d radii(0.5 * head.radii.x(), 0.32 * head.radii.y(),
                                0.55 * head.radii.z());
    specimen.primitives.push_back(MakePrimitive(
        std::string("eye_") + (side == 0 ? "l" : "r"), SpecimenPart::kBody,
        MakeEllipsoidMesh(centre, identity, radii, tol), {0.26f, 0.08f, 0.05f},
        &rng, options.seed + 31 * (side + 1)));
  }
  AddLegs(options, thorax, &rng, &specimen);
  AddAntennae(options, head, &rng, &specimen);
  if (options.wings) AddWings(options, thorax, &rng, &specimen);
  return specimen;
}

TriangleMesh Specimen::Mesh() const {
  TriangleMesh mesh;
  for (const SpecimenPrimitive& p : primitives) {
    TriangleMesh part = p.mesh;
    part.face_labels.assign(part.faces.size(), static_cast<int32_t>(p.part));
    mesh.Append(part);
  }
  return mesh;
}

size_t Specimen::NumTriangles() const {
  size_t n = 0;
  for (const SpecimenPrimitive& p : primitives) n += p.mesh.faces.size();
  return n;
}

double Specimen::BoundingRadius() const {
  double r = 0;
  for (const SpecimenPrimitive& p : primitives) {
    for (const Eigen::Vector3f& v : p.mesh.vertices) {
      r = std::max(r, static_cast<double>(v.norm()));
    }
  }
  return r;
}

}  // namespace ento3d
