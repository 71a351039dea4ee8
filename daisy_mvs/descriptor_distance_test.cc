#include "daisy_mvs/descriptor_distance.h"

#include <algorithm>
#include <random>
#include <vector>

#include <gtest/gtest.h>

namespace ento3d {
namespace {

// Masked distances by hand: all histograms = the plain distance; one of two
// histograms = its own sum, doubled (scaled by all / used).
TEST(DescriptorDistance, MaskedDistanceLeavesOutHistogramsAndRescales) {
  const uint8_t a[4] = {10, 20, 30, 40};
  const uint8_t b[4] = {13, 16, 30, 50};  // squares: 9 16 | 0 100
  EXPECT_EQ(DaisyDistanceSquared(a, b, 4), 125);
  EXPECT_EQ(MaskedDaisyDistanceSquared(a, b, 2, 2, 0b11, 2), 125);
  EXPECT_EQ(MaskedDaisyDistanceSquared(a, b, 2, 2, 0b01, 1), 50);
  EXPECT_EQ(MaskedDaisyDistanceSquared(a, b, 2, 2, 0b10, 1), 200);
}

// The vectorised distances against the scalar definition, on random values
// (extremes included) of every length up to 300 and random histogram masks.
TEST(DescriptorDistance, FastDistancesMatchTheDefinition) {
  std::mt19937 random(7);
  std::uniform_int_distribution<int> byte(0, 255);
  for (int size = 1; size <= 300; ++size) {
    std::vector<uint8_t> a(size), b(size), keep(size);
    for (int i = 0; i < size; ++i) {
      a[i] = i % 7 == 0 ? 255 : byte(random);
      b[i] = i % 7 == 0 ? 0 : byte(random);
    }
    int plain = 0;
    for (int i = 0; i < size; ++i) plain += (a[i] - b[i]) * (a[i] - b[i]);
    ASSERT_EQ(DaisyDistanceSquared(a.data(), b.data(), size), plain) << size;

    // The bilinear blend of four descriptors, with and without a mask.
    std::vector<std::vector<uint8_t>> corners(4, std::vector<uint8_t>(size));
    for (auto& corner : corners)
      for (uint8_t& v : corner) v = byte(random);
    const uint8_t* corner[4] = {corners[0].data(), corners[1].data(),
                                corners[2].data(), corners[3].data()};
    const float w[4] = {0.1f, 0.2f, 0.3f, 0.4f};
    for (int i = 0; i < size; ++i) keep[i] = byte(random) < 128 ? 0xff : 0;
    double blended = 0, blended_kept = 0;
    for (int i = 0; i < size; ++i) {
      double v = 0;
      for (int k = 0; k < 4; ++k) v += w[k] * corner[k][i];
      blended += (a[i] - v) * (a[i] - v);
      if (keep[i] != 0) blended_kept += (a[i] - v) * (a[i] - v);
    }
    EXPECT_NEAR(BlendedDaisyDistanceSquared(a.data(), corner, w, nullptr, size),
                blended, 1e-5 * blended + 1e-3)
        << size;
    EXPECT_NEAR(
        BlendedDaisyDistanceSquared(a.data(), corner, w, keep.data(), size),
        blended_kept, 1e-5 * blended_kept + 1e-3)
        << size;

    const int orientations = 4;
    if (size % orientations != 0 || size / orientations > 64) continue;
    const int histograms = size / orientations;
    uint64_t bits = 0;
    int used = 0;
    for (int h = 0; h < histograms; ++h) {
      const bool on = byte(random) < 160 || h == 0;
      bits |= uint64_t{on} << h;
      used += on;
      std::fill_n(keep.begin() + h * orientations, orientations,
                  on ? uint8_t{0xff} : uint8_t{0});
    }
    EXPECT_EQ(DaisyDistanceSquaredWhere(a.data(), b.data(), keep.data(), size) *
                  histograms / used,
              MaskedDaisyDistanceSquared(a.data(), b.data(), histograms,
                                         orientations, bits, used))
        << size;
  }
}

}  // namespace
}  // namespace ento3d
