// The semi-global matcher's heaviest kernels with AVX2 (sgm_kernels.hpp): census costs, one path
// step and the fused forward step, 32 disparities per operation and a 16-wide tail when D is an odd
// multiple of 16. Built with -mavx2 on x86-64 only; SgmMatcher calls them only when the CPU has
// AVX2 (the baseline stays SSE2). Same arithmetic, same results as the SSE2 kernels. Each ends
// with vzeroupper: the rest of the program is SSE2 code, and a dirty upper half of the AVX
// registers made it (OpenCV's StereoBM, our block matcher) two to three times slower.
#include <immintrin.h>

#include "perception/stereo/sgm_kernels.hpp"

namespace traverse::perception::sgm {

namespace {

inline __m256i load32(const std::uint8_t* p) {
  return _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p));
}
inline __m128i load16(const std::uint8_t* p) {
  return _mm_loadu_si128(reinterpret_cast<const __m128i*>(p));
}
inline void store32(void* p, __m256i v) {
  _mm256_storeu_si256(reinterpret_cast<__m256i*>(p), v);
}
inline void store16(void* p, __m128i v) {
  _mm_storeu_si128(reinterpret_cast<__m128i*>(p), v);
}

// Bits per byte from a 16-entry nibble table (pshufb).
inline __m256i popcount32(__m256i v) {
  const __m256i table = _mm256_setr_epi8(0, 1, 1, 2, 1, 2, 2, 3, 1, 2, 2, 3, 2, 3, 3, 4, 0, 1, 1, 2,
                                         1, 2, 2, 3, 1, 2, 2, 3, 2, 3, 3, 4);
  const __m256i low = _mm256_set1_epi8(0x0F);
  return _mm256_add_epi8(
      _mm256_shuffle_epi8(table, _mm256_and_si256(v, low)),
      _mm256_shuffle_epi8(table, _mm256_and_si256(_mm256_srli_epi16(v, 4), low)));
}
inline __m128i popcount16(__m128i v) {
  const __m128i table = _mm_setr_epi8(0, 1, 1, 2, 1, 2, 2, 3, 1, 2, 2, 3, 2, 3, 3, 4);
  const __m128i low = _mm_set1_epi8(0x0F);
  return _mm_add_epi8(_mm_shuffle_epi8(table, _mm_and_si128(v, low)),
                      _mm_shuffle_epi8(table, _mm_and_si128(_mm_srli_epi16(v, 4), low)));
}

inline int hmin_u8(__m128i m) {
  m = _mm_min_epu8(m, _mm_srli_si128(m, 8));
  m = _mm_min_epu8(m, _mm_srli_si128(m, 4));
  m = _mm_min_epu8(m, _mm_srli_si128(m, 2));
  m = _mm_min_epu8(m, _mm_srli_si128(m, 1));
  return _mm_cvtsi128_si32(m) & 0xFF;
}
inline int hmin_u8(__m256i v) {
  return hmin_u8(_mm_min_epu8(_mm256_castsi256_si128(v), _mm256_extracti128_si256(v, 1)));
}

// Hirschmüller 2008, eq. 13, as path_block in sgm_matcher.cpp.
inline __m256i path_block32(const std::uint8_t* prev, __m256i c, __m256i p1, __m256i jump,
                            __m256i m) {
  const __m256i same = load32(prev);
  const __m256i below = _mm256_add_epi8(load32(prev - 1), p1);
  const __m256i above = _mm256_add_epi8(load32(prev + 1), p1);
  const __m256i best = _mm256_min_epu8(_mm256_min_epu8(same, below), _mm256_min_epu8(above, jump));
  return _mm256_add_epi8(c, _mm256_sub_epi8(best, m));
}
inline __m128i path_block16(const std::uint8_t* prev, __m128i c, __m128i p1, __m128i jump,
                            __m128i m) {
  const __m128i same = load16(prev);
  const __m128i below = _mm_add_epi8(load16(prev - 1), p1);
  const __m128i above = _mm_add_epi8(load16(prev + 1), p1);
  const __m128i best = _mm_min_epu8(_mm_min_epu8(same, below), _mm_min_epu8(above, jump));
  return _mm_add_epi8(c, _mm_sub_epi8(best, m));
}

}  // namespace

bool avx2_available() {
  return __builtin_cpu_supports("avx2");
}

void costs_avx2(std::uint8_t* c, std::uint8_t l0, std::uint8_t l1, std::uint8_t l2,
                const std::uint8_t* r0, const std::uint8_t* r1, const std::uint8_t* r2, int nd) {
  const __m256i a0 = _mm256_set1_epi8(static_cast<char>(l0));
  const __m256i a1 = _mm256_set1_epi8(static_cast<char>(l1));
  const __m256i a2 = _mm256_set1_epi8(static_cast<char>(l2));
  int d = 0;
  for (; d + 32 <= nd; d += 32) {
    const __m256i h =
        _mm256_add_epi8(_mm256_add_epi8(popcount32(_mm256_xor_si256(a0, load32(r0 + d))),
                                        popcount32(_mm256_xor_si256(a1, load32(r1 + d)))),
                        popcount32(_mm256_xor_si256(a2, load32(r2 + d))));
    store32(c + d, h);
  }
  if (d < nd) {
    const __m128i h = _mm_add_epi8(
        _mm_add_epi8(popcount16(_mm_xor_si128(_mm256_castsi256_si128(a0), load16(r0 + d))),
                     popcount16(_mm_xor_si128(_mm256_castsi256_si128(a1), load16(r1 + d)))),
        popcount16(_mm_xor_si128(_mm256_castsi256_si128(a2), load16(r2 + d))));
    store16(c + d, h);
  }
  _mm256_zeroupper();  // the callers run SSE code: no AVX-to-SSE transition penalty
}

int path_avx2(const std::uint8_t* c, const std::uint8_t* prev, int m, int p1, int p2,
              std::uint8_t* out, int nd) {
  const __m256i vp1 = _mm256_set1_epi8(static_cast<char>(p1));
  const __m256i jump = _mm256_set1_epi8(static_cast<char>(m + p2));
  const __m256i vm = _mm256_set1_epi8(static_cast<char>(m));
  __m256i least = _mm256_set1_epi8(static_cast<char>(0xFF));
  int d = 0;
  for (; d + 32 <= nd; d += 32) {
    const __m256i l = path_block32(prev + d, load32(c + d), vp1, jump, vm);
    store32(out + d, l);
    least = _mm256_min_epu8(least, l);
  }
  __m128i least16 = _mm_min_epu8(_mm256_castsi256_si128(least), _mm256_extracti128_si256(least, 1));
  if (d < nd) {
    const __m128i l = path_block16(prev + d, load16(c + d), _mm256_castsi256_si128(vp1),
                                   _mm256_castsi256_si128(jump), _mm256_castsi256_si128(vm));
    store16(out + d, l);
    least16 = _mm_min_epu8(least16, l);
  }
  const int least_value = hmin_u8(least16);
  _mm256_zeroupper();
  return least_value;
}

// Paths `first` and `first + 1` over all disparities, their costs added to the sums: started from
// the right-to-left path (`first` 0) or from the sums so far. A path may write over its
// predecessor, so the next block's shifted predecessor is loaded before this block is stored. Two
// paths at a time keep every vector in a register.
template <int kFirst>
void two_paths(ForwardPixel& f, __m256i vp1, std::uint16_t* sums, int nd, __m128i& sum_min) {
  __m256i jump[2], vm[2], least[2], below[2];
  for (int j = 0; j < 2; ++j) {
    const int k = kFirst + j;
    jump[j] = _mm256_set1_epi8(static_cast<char>(f.m[k] + f.p2[k]));
    vm[j] = _mm256_set1_epi8(static_cast<char>(f.m[k]));
    least[j] = _mm256_set1_epi8(static_cast<char>(0xFF));
    below[j] = load32(f.prev[k] - 1);
  }
  __m256i least_sum = _mm256_set1_epi16(0x7FFF);
  int d = 0;
  for (; d + 32 <= nd; d += 32) {
    const __m256i c = load32(f.c + d);
    __m256i s0, s1;
    if constexpr (kFirst == 0) {
      const __m256i back = load32(f.back + d);
      s0 = _mm256_cvtepu8_epi16(_mm256_castsi256_si128(back));
      s1 = _mm256_cvtepu8_epi16(_mm256_extracti128_si256(back, 1));
    } else {
      s0 = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(sums + d));
      s1 = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(sums + d + 16));
    }
    for (int j = 0; j < 2; ++j) {
      const std::uint8_t* prev = f.prev[kFirst + j] + d;
      const __m256i same = load32(prev);
      const __m256i above = _mm256_add_epi8(load32(prev + 1), vp1);
      // The next block's (or the 16-wide tail's) shifted predecessor; the pads cover the end.
      const __m256i next_below = load32(prev + 31);
      const __m256i best = _mm256_min_epu8(_mm256_min_epu8(same, _mm256_add_epi8(below[j], vp1)),
                                           _mm256_min_epu8(above, jump[j]));
      const __m256i l = _mm256_add_epi8(c, _mm256_sub_epi8(best, vm[j]));
      store32(f.out[kFirst + j] + d, l);
      below[j] = next_below;
      least[j] = _mm256_min_epu8(least[j], l);
      s0 = _mm256_add_epi16(s0, _mm256_cvtepu8_epi16(_mm256_castsi256_si128(l)));
      s1 = _mm256_add_epi16(s1, _mm256_cvtepu8_epi16(_mm256_extracti128_si256(l, 1)));
    }
    store32(sums + d, s0);
    store32(sums + d + 16, s1);
    least_sum = _mm256_min_epi16(least_sum, _mm256_min_epi16(s0, s1));
  }
  __m128i least16[2];
  for (int j = 0; j < 2; ++j)
    least16[j] =
        _mm_min_epu8(_mm256_castsi256_si128(least[j]), _mm256_extracti128_si256(least[j], 1));
  sum_min =
      _mm_min_epi16(_mm256_castsi256_si128(least_sum), _mm256_extracti128_si256(least_sum, 1));
  if (d < nd) {
    const __m128i c = load16(f.c + d);
    const __m128i p1_16 = _mm256_castsi256_si128(vp1);
    __m128i s0, s1;
    if constexpr (kFirst == 0) {
      const __m128i back = load16(f.back + d);
      s0 = _mm_cvtepu8_epi16(back);
      s1 = _mm_cvtepu8_epi16(_mm_srli_si128(back, 8));
    } else {
      s0 = _mm_loadu_si128(reinterpret_cast<const __m128i*>(sums + d));
      s1 = _mm_loadu_si128(reinterpret_cast<const __m128i*>(sums + d + 8));
    }
    for (int j = 0; j < 2; ++j) {
      const std::uint8_t* prev = f.prev[kFirst + j] + d;
      const __m128i same = load16(prev);
      const __m128i above = _mm_add_epi8(load16(prev + 1), p1_16);
      const __m128i below16 = _mm_add_epi8(_mm256_castsi256_si128(below[j]), p1_16);
      const __m128i best = _mm_min_epu8(_mm_min_epu8(same, below16),
                                        _mm_min_epu8(above, _mm256_castsi256_si128(jump[j])));
      const __m128i l = _mm_add_epi8(c, _mm_sub_epi8(best, _mm256_castsi256_si128(vm[j])));
      store16(f.out[kFirst + j] + d, l);
      least16[j] = _mm_min_epu8(least16[j], l);
      s0 = _mm_add_epi16(s0, _mm_cvtepu8_epi16(l));
      s1 = _mm_add_epi16(s1, _mm_cvtepu8_epi16(_mm_srli_si128(l, 8)));
    }
    store16(sums + d, s0);
    store16(sums + d + 8, s1);
    sum_min = _mm_min_epi16(sum_min, _mm_min_epi16(s0, s1));
  }
  for (int j = 0; j < 2; ++j)
    f.least[kFirst + j] = hmin_u8(least16[j]);
}

void forward_avx2(ForwardPixel& f, int p1, std::uint16_t* sums, int nd) {
  const __m256i vp1 = _mm256_set1_epi8(static_cast<char>(p1));
  __m128i sum_min;
  two_paths<0>(f, vp1, sums, nd, sum_min);
  two_paths<2>(f, vp1, sums, nd, sum_min);
  // The sums are below 0x8000, so the unsigned minpos finds the signed least.
  f.least_sum = _mm_cvtsi128_si32(_mm_minpos_epu16(sum_min)) & 0xFFFF;
  _mm256_zeroupper();
}

// As winner_vector in sgm_matcher.cpp, 16 sums per step (D is a multiple of 16).
Winner winner_avx2(const std::uint16_t* sums, int least, int unique_scale, int nd) {
  Winner w{0, least, false};
  auto load = [&](int d) { return _mm256_loadu_si256(reinterpret_cast<const __m256i*>(sums + d)); };
  const __m256i lv = _mm256_set1_epi16(static_cast<short>(least));
  for (int d = 0;; d += 16) {  // the least is in some lane
    const unsigned bits =
        static_cast<unsigned>(_mm256_movemask_epi8(_mm256_cmpeq_epi16(load(d), lv)));
    if (bits != 0) {
      w.best = d + __builtin_ctz(bits) / 2;
      break;
    }
  }
  // Counts the sums within the limit (c * 100 <= best * scale), then takes out best - 1 .. best
  // + 1.
  const int limit = least * unique_scale / 100 + 1;
  const __m256i lim = _mm256_set1_epi16(static_cast<short>(limit));
  __m256i count = _mm256_setzero_si256();
  for (int d = 0; d < nd; d += 16)
    count = _mm256_sub_epi16(count, _mm256_cmpgt_epi16(lim, load(d)));
  __m128i c = _mm_add_epi16(_mm256_castsi256_si128(count), _mm256_extracti128_si256(count, 1));
  c = _mm_madd_epi16(c, _mm_set1_epi16(1));
  c = _mm_add_epi32(c, _mm_shuffle_epi32(c, _MM_SHUFFLE(1, 0, 3, 2)));
  c = _mm_add_epi32(c, _mm_shuffle_epi32(c, _MM_SHUFFLE(2, 3, 0, 1)));
  int close = _mm_cvtsi128_si32(c);
  for (int k = w.best > 0 ? w.best - 1 : 0; k <= w.best + 1 && k < nd; ++k)
    close -= sums[k] < limit;
  w.unique = close == 0;
  _mm256_zeroupper();
  return w;
}

}  // namespace traverse::perception::sgm
