// SplitMix64 (Steele, Lea and Flood, 2014): a 64-bit mixing function and
// the tiny generator built on it. Cheap enough to seed per element, where
// a value must follow from an index alone (the same every run).
#pragma once

#include <cstdint>

namespace ento3d {

// SplitMix64's finaliser: every input bit reaches every output bit.
inline uint64_t SplitMix64Mix(uint64_t z) {
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

// The top 53 bits of `bits` as a double in [0, 1).
inline double UnitFromBits(uint64_t bits) { return (bits >> 11) * 0x1.0p-53; }

class SplitMix64 {
 public:
  static constexpr uint64_t kGoldenGamma = 0x9e3779b97f4a7c15ULL;
  explicit SplitMix64(uint64_t seed) : state_(seed) {}
  uint64_t Next() { return SplitMix64Mix(state_ += kGoldenGamma); }
  // Uniform in [0, 1).
  double Uniform() { return UnitFromBits(Next()); }

 private:
  uint64_t state_;
};

}  // namespace ento3d
