// Distances between quantised DAISY descriptors (daisy_descriptor.h): the
// matcher's inner loop, billions of calls at 2736x1824. SSE2, part of every
// x86-64, takes 16 values per step, eight times the scalar loops, which stay
// as the definitions (and the code for other processors).
#pragma once

#include <cstdint>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace ento3d {

#if defined(__SSE2__)
namespace internal {

// acc += the squared differences of 16 bytes, as four 32-bit sums.
inline __m128i AddSquaredDifferences(__m128i acc, __m128i a, __m128i b) {
  const __m128i zero = _mm_setzero_si128();
  const __m128i lo =
      _mm_sub_epi16(_mm_unpacklo_epi8(a, zero), _mm_unpacklo_epi8(b, zero));
  const __m128i hi =
      _mm_sub_epi16(_mm_unpackhi_epi8(a, zero), _mm_unpackhi_epi8(b, zero));
  return _mm_add_epi32(
      acc, _mm_add_epi32(_mm_madd_epi16(lo, lo), _mm_madd_epi16(hi, hi)));
}

inline int HorizontalSum(__m128i acc) {
  acc = _mm_add_epi32(acc, _mm_shuffle_epi32(acc, 0x4e));
  acc = _mm_add_epi32(acc, _mm_shuffle_epi32(acc, 0xb1));
  return _mm_cvtsi128_si32(acc);
}

inline __m128i Load(const uint8_t* p) {
  return _mm_loadu_si128(reinterpret_cast<const __m128i*>(p));
}

// The four 32-bit float quarters of 16 bytes.
inline void ToFloats(__m128i bytes, __m128 out[4]) {
  const __m128i zero = _mm_setzero_si128();
  const __m128i lo = _mm_unpacklo_epi8(bytes, zero);
  const __m128i hi = _mm_unpackhi_epi8(bytes, zero);
  out[0] = _mm_cvtepi32_ps(_mm_unpacklo_epi16(lo, zero));
  out[1] = _mm_cvtepi32_ps(_mm_unpackhi_epi16(lo, zero));
  out[2] = _mm_cvtepi32_ps(_mm_unpacklo_epi16(hi, zero));
  out[3] = _mm_cvtepi32_ps(_mm_unpackhi_epi16(hi, zero));
}

}  // namespace internal
#endif

// Squared Euclidean distance between two quantised descriptors, in units of
// (1/255)^2.
inline int DaisyDistanceSquared(const uint8_t* a, const uint8_t* b, int size) {
  int i = 0, sum = 0;
#if defined(__SSE2__)
  __m128i acc = _mm_setzero_si128();
  for (; i + 16 <= size; i += 16)
    acc = internal::AddSquaredDifferences(acc, internal::Load(a + i),
                                          internal::Load(b + i));
  sum = internal::HorizontalSum(acc);
#endif
  for (; i < size; ++i) {
    const int d = static_cast<int>(a[i]) - static_cast<int>(b[i]);
    sum += d * d;
  }
  return sum;
}

// The same over the values whose `keep` byte is 0xff (the others must be 0),
// unscaled: a and b are both masked before their difference.
inline int DaisyDistanceSquaredWhere(const uint8_t* a, const uint8_t* b,
                                     const uint8_t* keep, int size) {
  int i = 0, sum = 0;
#if defined(__SSE2__)
  __m128i acc = _mm_setzero_si128();
  for (; i + 16 <= size; i += 16) {
    const __m128i k = internal::Load(keep + i);
    acc = internal::AddSquaredDifferences(
        acc, _mm_and_si128(k, internal::Load(a + i)),
        _mm_and_si128(k, internal::Load(b + i)));
  }
  sum = internal::HorizontalSum(acc);
#endif
  for (; i < size; ++i) {
    const int d =
        static_cast<int>(a[i] & keep[i]) - static_cast<int>(b[i] & keep[i]);
    sum += d * d;
  }
  return sum;
}

// Squared distance between descriptor `a` and the bilinear blend
// sum_k w[k] corner[k] of four descriptors, over the values whose `keep`
// byte is 0xff (keep null: all), unscaled; float, as the fine search along
// an epipolar line needs sub-pixel positions.
inline float BlendedDaisyDistanceSquared(const uint8_t* a,
                                         const uint8_t* const corner[4],
                                         const float w[4], const uint8_t* keep,
                                         int size) {
  int i = 0;
  float sum = 0;
#if defined(__SSE2__)
  const __m128i all = _mm_set1_epi8(static_cast<char>(0xff));
  __m128 acc = _mm_setzero_ps();
  for (; i + 16 <= size; i += 16) {
    const __m128i k = keep == nullptr ? all : internal::Load(keep + i);
    __m128 blend[4], part[4];
    internal::ToFloats(_mm_and_si128(k, internal::Load(a + i)), blend);
    for (int c = 0; c < 4; ++c) {
      internal::ToFloats(_mm_and_si128(k, internal::Load(corner[c] + i)), part);
      const __m128 wc = _mm_set1_ps(w[c]);
      for (int q = 0; q < 4; ++q)
        blend[q] = _mm_sub_ps(blend[q], _mm_mul_ps(wc, part[q]));
    }
    for (int q = 0; q < 4; ++q)
      acc = _mm_add_ps(acc, _mm_mul_ps(blend[q], blend[q]));
  }
  alignas(16) float lanes[4];
  _mm_store_ps(lanes, acc);
  sum = (lanes[0] + lanes[1]) + (lanes[2] + lanes[3]);
#endif
  for (; i < size; ++i) {
    if (keep != nullptr && keep[i] == 0) continue;
    const float v = w[0] * corner[0][i] + w[1] * corner[1][i] +
                    w[2] * corner[2][i] + w[3] * corner[3][i];
    const float d = static_cast<float>(a[i]) - v;
    sum += d * d;
  }
  return sum;
}

// The distance over the histograms whose bit is set in `histograms` (bit h =
// histogram h of `orientations` values), scaled by all / used so that it
// compares with full distances (for the ratio test and score sigma). The
// definition the matcher's HistogramMask follows.
inline int MaskedDaisyDistanceSquared(const uint8_t* a, const uint8_t* b,
                                      int num_histograms, int orientations,
                                      uint64_t histograms, int used) {
  int sum = 0;
  for (int h = 0; h < num_histograms; ++h) {
    if (((histograms >> h) & 1) == 0) continue;
    const int begin = h * orientations;
    for (int i = begin; i < begin + orientations; ++i) {
      const int d = static_cast<int>(a[i]) - static_cast<int>(b[i]);
      sum += d * d;
    }
  }
  return sum * num_histograms / used;
}

}  // namespace ento3d
