#include "synth/scene_noise.h"

#include <algorithm>
#include <cmath>

namespace ento3d {
namespace {

uint32_t Mix(uint32_t h) {
  // The finaliser of MurmurHash3: every input bit affects every output bit.
  h ^= h >> 16;
  h *= 0x85ebca6bu;
  h ^= h >> 13;
  h *= 0xc2b2ae35u;
  h ^= h >> 16;
  return h;
}

float LatticeValue(int x, int y, int z, uint32_t seed) {
  return 2.0f * HashToUnit(HashU32(static_cast<uint32_t>(x),
                                   static_cast<uint32_t>(y),
                                   static_cast<uint32_t>(z), seed)) -
         1.0f;
}

float Quintic(float t) { return t * t * t * (t * (t * 6 - 15) + 10); }

}  // namespace

uint32_t HashU32(uint32_t a, uint32_t b, uint32_t c, uint32_t d) {
  uint32_t h = Mix(a + 0x9e3779b9u);
  h = Mix(h ^ (b + 0x7f4a7c15u));
  h = Mix(h ^ (c + 0x94d049bbu));
  return Mix(h ^ (d + 0x2545f491u));
}

float ValueNoise3(const Eigen::Vector3f& p, uint32_t seed) {
  const float fx = std::floor(p.x()), fy = std::floor(p.y()),
              fz = std::floor(p.z());
  const int x = static_cast<int>(fx), y = static_cast<int>(fy),
            z = static_cast<int>(fz);
  const float u = Quintic(p.x() - fx), v = Quintic(p.y() - fy),
              w = Quintic(p.z() - fz);
  float c[2][2];
  for (int j = 0; j < 2; ++j) {
    for (int k = 0; k < 2; ++k) {
      const float a = LatticeValue(x, y + j, z + k, seed);
      const float b = LatticeValue(x + 1, y + j, z + k, seed);
      c[j][k] = a + u * (b - a);
    }
  }
  const float c0 = c[0][0] + v * (c[1][0] - c[0][0]);
  const float c1 = c[0][1] + v * (c[1][1] - c[0][1]);
  return c0 + w * (c1 - c0);
}

float FractalNoise3(const Eigen::Vector3f& p_mm, float wavelength_mm,
                    int octaves, float footprint_mm, uint32_t seed) {
  float sum = 0, amplitude = 1, norm = 0, wavelength = wavelength_mm;
  for (int i = 0; i < octaves; ++i) {
    // Full weight above 4 footprints, none below 2.
    const float keep =
        SmoothStep(2.0f * footprint_mm, 4.0f * footprint_mm, wavelength);
    norm += amplitude;
    if (keep > 0) {
      sum += keep * amplitude *
             ValueNoise3(p_mm / wavelength, seed + 1013u * (i + 1));
    }
    amplitude *= 0.5f;
    wavelength *= 0.5f;
  }
  return norm > 0 ? 1.6f * sum / norm : 0.0f;
}

float Spots3(const Eigen::Vector3f& p_mm, float cell_mm, float radius_mm,
             float density, float footprint_mm, uint32_t seed) {
  const Eigen::Vector3f q = p_mm / cell_mm;
  const int cx = static_cast<int>(std::floor(q.x()));
  const int cy = static_cast<int>(std::floor(q.y()));
  const int cz = static_cast<int>(std::floor(q.z()));
  // Spot centres stay within their cell's inner part, so a spot of radius
  // below a quarter cell only ever overlaps its own and adjacent cells.
  float best = 1e9f;
  for (int dz = -1; dz <= 1; ++dz) {
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        const uint32_t h = HashU32(cx + dx, cy + dy, cz + dz, seed);
        if (HashToUnit(h) >= density) continue;
        const Eigen::Vector3f centre(
            cx + dx + 0.25f + 0.5f * HashToUnit(HashU32(h, 1)),
            cy + dy + 0.25f + 0.5f * HashToUnit(HashU32(h, 2)),
            cz + dz + 0.25f + 0.5f * HashToUnit(HashU32(h, 3)));
        best = std::min(best, (q - centre).norm() * cell_mm);
      }
    }
  }
  const float edge = std::max(footprint_mm, 0.01f * cell_mm);
  const float spot =
      1.0f - SmoothStep(radius_mm - edge, radius_mm + edge, best);
  // Spots under two footprints across are replaced by their mean coverage
  // (on a random plane section the area fraction equals the volume one).
  const float mean = density * 4.18879f * radius_mm * radius_mm * radius_mm /
                     (cell_mm * cell_mm * cell_mm);
  const float keep =
      SmoothStep(1.0f * footprint_mm, 2.0f * footprint_mm, radius_mm);
  return keep * spot + (1.0f - keep) * std::min(1.0f, mean);
}

}  // namespace ento3d
