// The few 128-bit operations the disparity matcher's vector kernel needs (DESIGN.md section 3;
// paper section 3.1.1), on GCC/Clang vector types. Plain arithmetic is left to the compiler, which
// lowers it to SSE2 on x86-64 and NEON on aarch64; the handful of operations it lowers badly
// (widening, horizontal minimum, lane masks to bits) use SSE2 or NEON intrinsics where they exist
// and plain lane loops elsewhere (armhf without NEON), so every board gets the same results.
// Internal to perception/stereo: included by disparity_matcher.cpp only.
#pragma once

#include <cstdint>
#include <cstring>

#if defined(__SSE2__)
#include <emmintrin.h>
#elif defined(__aarch64__) && defined(__ARM_NEON)
#include <arm_neon.h>
#endif

namespace traverse::perception::simd {

using U8x16 = std::uint8_t __attribute__((vector_size(16)));
using U16x8 = std::uint16_t __attribute__((vector_size(16)));
using I16x8 = std::int16_t __attribute__((vector_size(16)));
constexpr int kLanes16 = 8;

inline U8x16 load_u8x16(const std::uint8_t* p) {
  U8x16 v;
  std::memcpy(&v, p, sizeof(v));
  return v;
}
inline U16x8 load_u16x8(const std::uint16_t* p) {
  U16x8 v;
  std::memcpy(&v, p, sizeof(v));
  return v;
}
inline I16x8 load_i16x8(const std::int16_t* p) {
  I16x8 v;
  std::memcpy(&v, p, sizeof(v));
  return v;
}
inline void store(std::uint16_t* p, U16x8 v) {
  std::memcpy(p, &v, sizeof(v));
}
inline void store(std::int16_t* p, I16x8 v) {
  std::memcpy(p, &v, sizeof(v));
}
inline U8x16 splat_u8(std::uint8_t v) {
  return U8x16{} + v;
}
inline I16x8 splat_i16(std::int16_t v) {
  return I16x8{} + v;
}

// |a - b| per byte: max - min (pmaxub/pminub on SSE2, one vabd on NEON).
inline U8x16 abs_diff(U8x16 a, U8x16 b) {
#if defined(__aarch64__) && defined(__ARM_NEON)
  return reinterpret_cast<U8x16>(
      vabdq_u8(reinterpret_cast<uint8x16_t>(a), reinterpret_cast<uint8x16_t>(b)));
#else
  return (a > b ? a : b) - (a < b ? a : b);
#endif
}

// Zero-extends the low or high eight bytes to 16 bits.
inline U16x8 widen_lo(U8x16 v) {
#if defined(__SSE2__)
  return reinterpret_cast<U16x8>(_mm_unpacklo_epi8(reinterpret_cast<__m128i>(v), __m128i{}));
#elif defined(__aarch64__) && defined(__ARM_NEON)
  return reinterpret_cast<U16x8>(vmovl_u8(vget_low_u8(reinterpret_cast<uint8x16_t>(v))));
#else
  U16x8 r;
  for (int i = 0; i < kLanes16; ++i)
    r[i] = v[i];
  return r;
#endif
}
inline U16x8 widen_hi(U8x16 v) {
#if defined(__SSE2__)
  return reinterpret_cast<U16x8>(_mm_unpackhi_epi8(reinterpret_cast<__m128i>(v), __m128i{}));
#elif defined(__aarch64__) && defined(__ARM_NEON)
  return reinterpret_cast<U16x8>(vmovl_high_u8(reinterpret_cast<uint8x16_t>(v)));
#else
  U16x8 r;
  for (int i = 0; i < kLanes16; ++i)
    r[i] = v[i + kLanes16];
  return r;
#endif
}

inline I16x8 min_i16(I16x8 a, I16x8 b) {
  return a < b ? a : b;
}

inline I16x8 max_i16(I16x8 a, I16x8 b) {
  return a > b ? a : b;
}

// Values known to be in 0..255, two vectors to one.
inline U8x16 narrow_u8(I16x8 lo, I16x8 hi) {
#if defined(__SSE2__)
  return reinterpret_cast<U8x16>(
      _mm_packus_epi16(reinterpret_cast<__m128i>(lo), reinterpret_cast<__m128i>(hi)));
#elif defined(__aarch64__) && defined(__ARM_NEON)
  return reinterpret_cast<U8x16>(vcombine_u8(vqmovun_s16(reinterpret_cast<int16x8_t>(lo)),
                                             vqmovun_s16(reinterpret_cast<int16x8_t>(hi))));
#else
  U8x16 r;
  for (int i = 0; i < kLanes16; ++i) {
    r[i] = static_cast<std::uint8_t>(lo[i]);
    r[i + kLanes16] = static_cast<std::uint8_t>(hi[i]);
  }
  return r;
#endif
}
inline void store(std::uint8_t* p, U8x16 v) {
  std::memcpy(p, &v, sizeof(v));
}

inline int horizontal_min(I16x8 v) {
#if defined(__SSE2__)
  __m128i m = reinterpret_cast<__m128i>(v);
  m = _mm_min_epi16(m, _mm_shuffle_epi32(m, _MM_SHUFFLE(1, 0, 3, 2)));
  m = _mm_min_epi16(m, _mm_shuffle_epi32(m, _MM_SHUFFLE(2, 3, 0, 1)));
  m = _mm_min_epi16(m, _mm_shufflelo_epi16(m, _MM_SHUFFLE(2, 3, 0, 1)));
  return static_cast<std::int16_t>(_mm_cvtsi128_si32(m));
#elif defined(__aarch64__) && defined(__ARM_NEON)
  return vminvq_s16(reinterpret_cast<int16x8_t>(v));
#else
  int m = v[0];
  for (int i = 1; i < kLanes16; ++i)
    m = v[i] < m ? v[i] : m;
  return m;
#endif
}

// A comparison result (lanes all ones or all zeros) as eight bits, lane i in bit i.
inline unsigned mask_bits(I16x8 mask) {
#if defined(__SSE2__)
  const __m128i m = reinterpret_cast<__m128i>(mask);
  return static_cast<unsigned>(_mm_movemask_epi8(_mm_packs_epi16(m, __m128i{})));
#elif defined(__aarch64__) && defined(__ARM_NEON)
  const uint16x8_t weights = {1, 2, 4, 8, 16, 32, 64, 128};
  return vaddvq_u16(vandq_u16(reinterpret_cast<uint16x8_t>(mask), weights));
#else
  unsigned bits = 0;
  for (int i = 0; i < kLanes16; ++i)
    bits |= mask[i] != 0 ? 1U << i : 0U;
  return bits;
#endif
}

// Two comparison results as sixteen bits, lane i of `lo` in bit i, of `hi` in bit 8 + i.
inline unsigned mask_bits(I16x8 lo, I16x8 hi) {
#if defined(__SSE2__)
  return static_cast<unsigned>(_mm_movemask_epi8(
      _mm_packs_epi16(reinterpret_cast<__m128i>(lo), reinterpret_cast<__m128i>(hi))));
#else
  return mask_bits(lo) | mask_bits(hi) << kLanes16;
#endif
}

inline U8x16 min_u8(U8x16 a, U8x16 b) {
  return a < b ? a : b;
}

// Bits set in each byte (census Hamming distances). NEON counts bytes in one instruction; SSE2
// has no byte shuffle, so the classic halving sums, with 16-bit shifts masked back to bytes.
inline U8x16 popcount_u8(U8x16 v) {
#if defined(__aarch64__) && defined(__ARM_NEON)
  return reinterpret_cast<U8x16>(vcntq_u8(reinterpret_cast<uint8x16_t>(v)));
#elif defined(__SSE2__)
  const U16x8 w = reinterpret_cast<U16x8>(v);
  v -= reinterpret_cast<U8x16>(w >> 1) & 0x55;
  const U16x8 w2 = reinterpret_cast<U16x8>(v);
  v = (v & 0x33) + (reinterpret_cast<U8x16>(w2 >> 2) & 0x33);
  const U16x8 w4 = reinterpret_cast<U16x8>(v);
  return (v + reinterpret_cast<U8x16>(w4 >> 4)) & 0x0F;
#else
  U8x16 r;
  for (int i = 0; i < 16; ++i)
    r[i] = static_cast<std::uint8_t>(__builtin_popcount(v[i]));
  return r;
#endif
}

inline int horizontal_min_u8(U8x16 v) {
#if defined(__SSE2__)
  __m128i m = reinterpret_cast<__m128i>(v);
  m = _mm_min_epu8(m, _mm_srli_si128(m, 8));
  m = _mm_min_epu8(m, _mm_srli_si128(m, 4));
  m = _mm_min_epu8(m, _mm_srli_si128(m, 2));
  m = _mm_min_epu8(m, _mm_srli_si128(m, 1));
  return _mm_cvtsi128_si32(m) & 0xFF;
#elif defined(__aarch64__) && defined(__ARM_NEON)
  return vminvq_u8(reinterpret_cast<uint8x16_t>(v));
#else
  int m = v[0];
  for (int i = 1; i < 16; ++i)
    m = v[i] < m ? v[i] : m;
  return m;
#endif
}

}  // namespace traverse::perception::simd
