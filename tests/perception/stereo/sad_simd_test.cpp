// The matcher's vector helpers (perception/stereo/sad_simd.hpp) against plain lane loops, on
// every board: on x86-64 they are SSE2 intrinsics, on aarch64 NEON, on armhf plain vector code, so
// this is where a wrong intrinsic would show first (DESIGN.md section 10: unit tests also run
// under qemu).
#include "perception/stereo/sad_simd.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <random>

namespace traverse::perception::simd {
namespace {

struct Bytes {
  std::uint8_t v[16];
};

Bytes random_bytes(std::mt19937& rng) {
  Bytes b;
  for (auto& x : b.v)
    x = static_cast<std::uint8_t>(rng() >> 24);
  return b;
}

TEST(SadSimd, ByteDifferencesAndWideningMatchLaneLoops) {
  std::mt19937 rng(5);
  for (int trial = 0; trial < 1000; ++trial) {
    const Bytes a = random_bytes(rng), b = random_bytes(rng);
    const U8x16 d = abs_diff(load_u8x16(a.v), load_u8x16(b.v));
    const U16x8 lo = widen_lo(d), hi = widen_hi(d);
    for (int i = 0; i < 16; ++i) {
      const int want = a.v[i] > b.v[i] ? a.v[i] - b.v[i] : b.v[i] - a.v[i];
      ASSERT_EQ(d[i], want);
      ASSERT_EQ(i < 8 ? lo[i] : hi[i - 8], want);
    }
  }
}

TEST(SadSimd, MinimaNarrowingAndMasksMatchLaneLoops) {
  std::mt19937 rng(6);
  for (int trial = 0; trial < 1000; ++trial) {
    I16x8 a, b;
    for (int i = 0; i < kLanes16; ++i) {
      a[i] = static_cast<std::int16_t>(rng() >> 16);
      b[i] = static_cast<std::int16_t>(rng() >> 16);
    }
    // Now and then equal lanes, so that masks and minima see ties.
    if (trial % 3 == 0)
      b[trial % kLanes16] = a[trial % kLanes16];
    const I16x8 mn = min_i16(a, b), mx = max_i16(a, b);
    int least = a[0];
    unsigned bits = 0;
    for (int i = 0; i < kLanes16; ++i) {
      ASSERT_EQ(mn[i], a[i] < b[i] ? a[i] : b[i]);
      ASSERT_EQ(mx[i], a[i] > b[i] ? a[i] : b[i]);
      least = a[i] < least ? a[i] : least;
      bits |= a[i] <= b[i] ? 1U << i : 0U;
    }
    ASSERT_EQ(horizontal_min(a), least);
    ASSERT_EQ(mask_bits(a <= b), bits);
    ASSERT_EQ(mask_bits(a <= b, b <= a), bits | mask_bits(b <= a) << 8);

    I16x8 p, q;
    for (int i = 0; i < kLanes16; ++i) {
      p[i] = static_cast<std::int16_t>(rng() % 256);
      q[i] = static_cast<std::int16_t>(rng() % 256);
    }
    const U8x16 n = narrow_u8(p, q);
    for (int i = 0; i < kLanes16; ++i) {
      ASSERT_EQ(n[i], p[i]);
      ASSERT_EQ(n[i + kLanes16], q[i]);
    }
  }
}

// The semi-global matcher's byte helpers: census Hamming counts, byte minima.
TEST(SadSimd, BytePopcountAndMinimaMatchLaneLoops) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 1000; ++trial) {
    const Bytes a = random_bytes(rng), b = random_bytes(rng);
    const U8x16 va = load_u8x16(a.v), vb = load_u8x16(b.v);
    const U8x16 count = popcount_u8(va);
    const U8x16 mn = min_u8(va, vb);
    int least = 255;
    for (int i = 0; i < 16; ++i) {
      ASSERT_EQ(count[i], __builtin_popcount(a.v[i]));
      ASSERT_EQ(mn[i], a.v[i] < b.v[i] ? a.v[i] : b.v[i]);
      least = a.v[i] < least ? a.v[i] : least;
    }
    ASSERT_EQ(horizontal_min_u8(va), least);
  }
  // The extremes: all bits, no bits, the least in the first and in the last lane.
  const U8x16 ones = splat_u8(0xFF), zeros = splat_u8(0);
  for (int i = 0; i < 16; ++i) {
    ASSERT_EQ(popcount_u8(ones)[i], 8);
    ASSERT_EQ(popcount_u8(zeros)[i], 0);
  }
  U8x16 v = splat_u8(200);
  v[15] = 3;
  EXPECT_EQ(horizontal_min_u8(v), 3);
  v[0] = 1;
  EXPECT_EQ(horizontal_min_u8(v), 1);
}

}  // namespace
}  // namespace traverse::perception::simd
