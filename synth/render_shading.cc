#include "synth/render_shading.h"

#include <algorithm>
#include <cmath>

#include "synth/scene_noise.h"

namespace ento3d {
namespace {

// Streaks along `axis`: noise stretched `along_mm` along it and `across_mm`
// across it, faded out when the streaks are narrower than the footprint.
float Streaks(const Eigen::Vector3f& p, const Eigen::Vector3f& axis,
              float along_mm, float across_mm, float footprint_mm,
              uint32_t seed) {
  const float keep =
      SmoothStep(1.5f * footprint_mm, 3.0f * footprint_mm, across_mm);
  if (keep <= 0) return 0;
  const float along = p.dot(axis);
  const Eigen::Vector3f across = p - along * axis;
  const Eigen::Vector3f q = across / across_mm + axis * (along / along_mm);
  return keep * ValueNoise3(q, seed);
}

// Coverage of a line of half width `half_width` at distance `distance`,
// area-preserving when the line is thinner than the footprint.
float LineCoverage(float distance, float half_width, float footprint_mm) {
  const float width = std::max(half_width, 0.5f * footprint_mm);
  const float soft = 0.5f * footprint_mm;
  return (half_width / width) *
         (1.0f - SmoothStep(width - soft, width + soft, distance));
}

}  // namespace

Eigen::Vector3f SurfaceAlbedo(const SpecimenPrimitive& primitive,
                              const SpecimenOptions& options,
                              const Eigen::Vector3f& p, float footprint_mm) {
  const uint32_t seed = primitive.texture_seed;
  const float scale = static_cast<float>(options.body_length_mm / 15.0);
  float factor;
  if (options.texture == TextureStrength::kWeak) {
    factor =
        1.0f + 0.06f * FractalNoise3(p, 3.0f * scale, 2, footprint_mm, seed);
  } else {
    const float noise = FractalNoise3(p, 1.6f * scale, 6, footprint_mm, seed);
    const float spots =
        Spots3(p, 0.9f * scale, 0.2f * scale, 0.6f, footprint_mm, seed + 1);
    const float light_spots =
        Spots3(p, 1.3f * scale, 0.15f * scale, 0.4f, footprint_mm, seed + 2);
    const float streaks = 0.6f * Streaks(p, primitive.streak_axis, 0.8f, 0.12f,
                                         footprint_mm, seed + 3) +
                          0.4f * Streaks(p, primitive.streak_axis, 0.4f, 0.04f,
                                         footprint_mm, seed + 4);
    factor = (1.0f + 0.7f * noise) * (1.0f - 0.55f * spots) *
             (1.0f + 0.6f * light_spots) * (1.0f + 0.35f * streaks);
  }
  return (primitive.base_color * std::max(0.0f, factor)).cwiseMin(1.0f);
}

float WingOpacity(const SpecimenPrimitive& wing, const SpecimenOptions& options,
                  const Eigen::Vector3f& p, float footprint_mm,
                  Eigen::Vector3f* albedo) {
  const Eigen::Vector3f d = p - wing.wing_origin;
  const float length = wing.wing_length;
  const float s = std::clamp(d.dot(wing.wing_u) / length, 0.0f, 1.0f);
  const float half_width =
      wing.wing_half_width * static_cast<float>(WingHalfWidthProfile(s));
  const float w =
      d.dot(wing.wing_v) -
      wing.wing_half_width * static_cast<float>(WingCentreProfile(s));
  const float t = w / std::max(half_width, 1e-6f);
  const float vein_half_width =
      static_cast<float>(0.002 * options.body_length_mm) * (1.3f - 0.6f * s);
  float vein = 0;
  // Longitudinal veins converge toward the base; the costa runs along the
  // leading edge and is thicker.
  const float longitudinal[] = {-0.62f, -0.18f, 0.28f, 0.66f};
  for (float tk : longitudinal) {
    vein = std::max(vein, LineCoverage(std::abs(t - tk) * half_width,
                                       vein_half_width, footprint_mm));
  }
  vein = std::max(vein, LineCoverage(std::abs(t - 0.95f) * half_width,
                                     1.6f * vein_half_width, footprint_mm));
  const float cross[] = {0.3f, 0.52f, 0.72f};
  if (std::abs(t) < 0.95f) {
    for (float sk : cross) {
      vein = std::max(vein, LineCoverage(std::abs(s - sk) * length,
                                         0.8f * vein_half_width, footprint_mm));
    }
  }
  const Eigen::Vector3f membrane =
      wing.base_color * (1.0f + 0.08f * FractalNoise3(p, 1.0f, 3, footprint_mm,
                                                      wing.texture_seed));
  const Eigen::Vector3f vein_color(0.22f, 0.15f, 0.09f);
  *albedo = (membrane + vein * (vein_color - membrane)).cwiseMin(1.0f);
  const float a = static_cast<float>(options.wing_opacity);
  const float b = static_cast<float>(options.vein_opacity);
  return a + vein * (b - a);
}

}  // namespace ento3d
