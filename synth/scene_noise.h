// Seeded procedural solid noise for the synthetic specimen's texture. Solid
// (3D) so that a surface point looks the same from every view, which is what
// photo-consistency needs; band-limited by the pixel footprint so textures
// do not alias at low resolution.
#pragma once

#include <cstdint>

#include <Eigen/Core>

namespace ento3d {

// A well-mixed 32-bit hash of the arguments (deterministic across runs).
uint32_t HashU32(uint32_t a, uint32_t b = 0, uint32_t c = 0, uint32_t d = 0);
// Maps a hash to [0, 1).
inline float HashToUnit(uint32_t h) { return (h >> 8) * (1.0f / 16777216.0f); }

// Smooth value noise in [-1, 1] with a unit lattice.
float ValueNoise3(const Eigen::Vector3f& p, uint32_t seed);

// Sum of `octaves` value-noise octaves, the first with wavelength
// `wavelength_mm`, each next one half as long and half as strong. Octaves
// shorter than two `footprint_mm` fade out (they would alias). About [-1, 1].
float FractalNoise3(const Eigen::Vector3f& p_mm, float wavelength_mm,
                    int octaves, float footprint_mm, uint32_t seed);

// Round spots on a jittered grid of `cell_mm` cells, one per cell with
// probability `density`: 1 inside a spot, 0 outside, a soft edge of about a
// footprint; fades to its mean when spots get smaller than the footprint.
float Spots3(const Eigen::Vector3f& p_mm, float cell_mm, float radius_mm,
             float density, float footprint_mm, uint32_t seed);

// Smooth step from 0 (x <= a) to 1 (x >= b).
inline float SmoothStep(float a, float b, float x) {
  const float t = (x - a) / (b - a);
  const float c = t < 0 ? 0 : (t > 1 ? 1 : t);
  return c * c * (3 - 2 * c);
}

}  // namespace ento3d
