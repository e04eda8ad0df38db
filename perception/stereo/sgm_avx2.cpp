// The semi-global matcher's heaviest kernels with AVX2 (sgm_kernels.hpp): census transform and
// costs, one path step and the fused forward step with its winner, 32 pixels or disparities per
// operation and a 16-wide tail when D is an odd multiple of 16. Built with -mavx2 on x86-64 only;
// SgmMatcher calls them only when the CPU has AVX2 (the baseline stays SSE2). Same arithmetic,
// same results as the SSE2 kernels. Each ends with vzeroupper: the rest of the program is SSE2
// code, and a dirty upper half of the AVX registers made it (OpenCV's StereoBM, our block
// matcher) two to three times slower.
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

// Hirschmüller 2008, eq. 13, over one pixel's D disparities (path_scalar in sgm_matcher.cpp).
inline int path_step(const std::uint8_t* c, const std::uint8_t* prev, int m, int p1, int p2,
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
  return hmin_u8(least16);
}

}  // namespace

bool avx2_available() {
  return __builtin_cpu_supports("avx2");
}

inline void pixel_costs(std::uint8_t* c, std::uint8_t l0, std::uint8_t l1, std::uint8_t l2,
                        const std::uint8_t* r0, const std::uint8_t* r1, const std::uint8_t* r2,
                        int nd) {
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
}

void costs_row_avx2(std::uint8_t* costs, const std::uint8_t* left, std::ptrdiff_t lp,
                    const std::uint8_t* right, std::ptrdiff_t rp, int width, int nd) {
  for (int x = 0; x < width; ++x) {
    const std::uint8_t* r = right + (width - 1 - x);
    pixel_costs(costs + static_cast<std::ptrdiff_t>(x) * nd, left[x], left[x + lp],
                left[x + 2 * lp], r, r + rp, r + 2 * rp, nd);
  }
  _mm256_zeroupper();  // the callers run SSE code: no AVX-to-SSE transition penalty
}

// The census bits of 32 pixels per step: a neighbour darker than the centre sets its bit (AVX2
// compares signed bytes, so both sides have their sign bit flipped first).
int census_row_avx2(const std::uint8_t* const rows[5], int x0, int x1, std::uint8_t* p0,
                    std::uint8_t* p1, std::uint8_t* p2) {
  const __m256i flip = _mm256_set1_epi8(static_cast<char>(0x80));
  int x = x0;
  for (; x + 32 <= x1; x += 32) {
    const __m256i centre = _mm256_xor_si256(load32(rows[2] + x), flip);
    __m256i planes[3] = {_mm256_setzero_si256(), _mm256_setzero_si256(), _mm256_setzero_si256()};
    int b = 0;
    for (int k = 0; k < 5; ++k) {
      for (int dx = -2; dx <= 2; ++dx) {
        if (k == 2 && dx == 0)
          continue;
        const __m256i n = _mm256_xor_si256(load32(rows[k] + x + dx), flip);
        const __m256i darker = _mm256_cmpgt_epi8(centre, n);
        planes[b >> 3] = _mm256_or_si256(
            planes[b >> 3],
            _mm256_and_si256(darker, _mm256_set1_epi8(static_cast<char>(1U << (b & 7)))));
        ++b;
      }
    }
    store32(p0 + x, planes[0]);
    store32(p1 + x, planes[1]);
    store32(p2 + x, planes[2]);
  }
  _mm256_zeroupper();
  return x;
}

int path_avx2(const std::uint8_t* c, const std::uint8_t* prev, int m, int p1, int p2,
              std::uint8_t* out, int nd) {
  const int least = path_step(c, prev, m, p1, p2, out, nd);
  _mm256_zeroupper();
  return least;
}

// The winner of one pixel's sums, 16 at a time as the forward step makes them: each lane (the
// disparities d = lane mod 16) keeps its least sum, the first disparity it occurred at and the
// least of its other sums. The lanes holding the overall least give the first such disparity;
// the least sum outside best - 1 .. best + 1 is then each lane's least, or its second where the
// lane's least sits at best - 1, best or best + 1 (no lane holds two of those). No branch on the
// data, no second pass over the sums.
class LaneWinner {
 public:
  explicit LaneWinner(int searchable)
      : last_(_mm256_set1_epi16(static_cast<short>(searchable - 1))) {}

  // Sums s of the disparities lane_d (each lane's in ascending order over the calls). kEdge: some
  // of the disparities (near the left edge) may not win.
  template <bool kEdge>
  void add(__m256i s, __m256i lane_d) {
    if constexpr (kEdge)
      s = _mm256_blendv_epi8(s, none_, _mm256_cmpgt_epi16(lane_d, last_));
    const __m256i lower = _mm256_cmpgt_epi16(least_, s);
    second_ = _mm256_blendv_epi8(_mm256_min_epi16(second_, s), least_, lower);
    least_ = _mm256_min_epi16(least_, s);
    first_ = _mm256_blendv_epi8(first_, lane_d, lower);
  }

  Winner result(int unique_scale) const {
    Winner w;
    w.cost = hmin_u16(least_);  // the sums are below 0x8000
    const __m256i is_least =
        _mm256_cmpeq_epi16(least_, _mm256_set1_epi16(static_cast<short>(w.cost)));
    // Lanes without the least get 0xFFFF; the least of the rest is the first disparity.
    w.best = hmin_u16(_mm256_or_si256(first_, _mm256_xor_si256(is_least, _mm256_set1_epi16(-1))));
    const __m256i near = _mm256_cmpgt_epi16(
        _mm256_set1_epi16(2),
        _mm256_abs_epi16(_mm256_sub_epi16(first_, _mm256_set1_epi16(static_cast<short>(w.best)))));
    const int runner_up = hmin_u16(_mm256_blendv_epi8(least_, second_, near));
    w.unique = runner_up * 100 > w.cost * unique_scale;
    return w;
  }

 private:
  static int hmin_u16(__m256i v) {
    const __m128i m = _mm_min_epu16(_mm256_castsi256_si128(v), _mm256_extracti128_si256(v, 1));
    return _mm_cvtsi128_si32(_mm_minpos_epu16(m)) & 0xFFFF;
  }

  const __m256i none_ = _mm256_set1_epi16(static_cast<short>(kNoCost));
  const __m256i last_;
  __m256i least_ = none_;
  __m256i second_ = none_;
  __m256i first_ = _mm256_setzero_si256();
};

// Where disparity d's sum sits in the sums buffer: two_paths widens each block of 32 path costs in
// the lanes of unpacklo / unpackhi (d 0-7 and 16-23, then 8-15 and 24-31: bits 3 and 4 of d
// swapped), cheaper than a lane-crossing widening; the 16-wide tail keeps its order.
inline int sum_index(int d, int nd) {
  if (d >= nd / 32 * 32)
    return d;
  const int r = d & 31;
  return (d & ~31) | (r & 7) | ((r & 8) << 1) | ((r & 16) >> 1);
}

// Paths `first` and `first + 1` over all disparities, their costs added to the sums: started from
// the right-to-left path (`first` 0) or from the sums so far; the last pair (kWinner) also finds
// their winner. A path may write over its predecessor, so the next block's shifted
// predecessor is loaded before this block is stored. Two paths at a time keep every vector in a
// register.
template <int kFirst, bool kWinner, bool kEdge, bool kPairs>
void two_paths(ForwardPixel& f, __m256i vp1, std::uint16_t* sums, int nd) {
  // The pointers in locals: the byte stores below may alias `f` as far as the compiler knows, and
  // reloading them after every store cost a sixth of the forward step.
  const std::uint8_t* const cost = f.c;
  const std::uint8_t* const back_path = f.back;
  const std::uint8_t* const prev_path[2] = {f.prev[kFirst], f.prev[kFirst + 1]};
  std::uint8_t* const out_path[2] = {f.out[kFirst], f.out[kFirst + 1]};
  __m256i jump[2], vm[2], least[2], below[2];
  for (int j = 0; j < 2; ++j) {
    const int k = kFirst + j;
    jump[j] = _mm256_set1_epi8(static_cast<char>(f.m[k] + f.p2[k]));
    vm[j] = _mm256_set1_epi8(static_cast<char>(f.m[k]));
    least[j] = _mm256_set1_epi8(static_cast<char>(0xFF));
    below[j] = load32(prev_path[j] - 1);
  }
  const __m256i zero = _mm256_setzero_si256();
  LaneWinner winner(f.searchable);
  // The disparities of the unpacklo and unpackhi lanes (sum_index).
  __m256i lanes_lo = _mm256_setr_epi16(0, 1, 2, 3, 4, 5, 6, 7, 16, 17, 18, 19, 20, 21, 22, 23);
  __m256i lanes_hi = _mm256_add_epi16(lanes_lo, _mm256_set1_epi16(8));
  int d = 0;
  for (; d + 32 <= nd; d += 32) {
    const __m256i c = load32(cost + d);
    __m256i l[2];
    for (int j = 0; j < 2; ++j) {
      const std::uint8_t* prev = prev_path[j] + d;
      const __m256i same = load32(prev);
      const __m256i above = _mm256_add_epi8(load32(prev + 1), vp1);
      // The next block's (or the 16-wide tail's) shifted predecessor; the pads cover the end.
      const __m256i next_below = load32(prev + 31);
      const __m256i best = _mm256_min_epu8(_mm256_min_epu8(same, _mm256_add_epi8(below[j], vp1)),
                                           _mm256_min_epu8(above, jump[j]));
      l[j] = _mm256_add_epi8(c, _mm256_sub_epi8(best, vm[j]));
      store32(out_path[j] + d, l[j]);
      below[j] = next_below;
      least[j] = _mm256_min_epu8(least[j], l[j]);
    }
    // kPairs: two path costs (each <= 24 + P2 <= 127) add up exactly in a byte.
    __m256i s0, s1;
    if constexpr (kFirst == 0) {
      const __m256i back = load32(back_path + d);
      if constexpr (kPairs) {
        const __m256i pair = _mm256_add_epi8(back, l[0]);
        s0 = _mm256_add_epi16(_mm256_unpacklo_epi8(pair, zero), _mm256_unpacklo_epi8(l[1], zero));
        s1 = _mm256_add_epi16(_mm256_unpackhi_epi8(pair, zero), _mm256_unpackhi_epi8(l[1], zero));
      } else {
        s0 = _mm256_add_epi16(
            _mm256_unpacklo_epi8(back, zero),
            _mm256_add_epi16(_mm256_unpacklo_epi8(l[0], zero), _mm256_unpacklo_epi8(l[1], zero)));
        s1 = _mm256_add_epi16(
            _mm256_unpackhi_epi8(back, zero),
            _mm256_add_epi16(_mm256_unpackhi_epi8(l[0], zero), _mm256_unpackhi_epi8(l[1], zero)));
      }
    } else {
      s0 = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(sums + d));
      s1 = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(sums + d + 16));
      if constexpr (kPairs) {
        const __m256i pair = _mm256_add_epi8(l[0], l[1]);
        s0 = _mm256_add_epi16(s0, _mm256_unpacklo_epi8(pair, zero));
        s1 = _mm256_add_epi16(s1, _mm256_unpackhi_epi8(pair, zero));
      } else {
        s0 = _mm256_add_epi16(s0, _mm256_add_epi16(_mm256_unpacklo_epi8(l[0], zero),
                                                   _mm256_unpacklo_epi8(l[1], zero)));
        s1 = _mm256_add_epi16(s1, _mm256_add_epi16(_mm256_unpackhi_epi8(l[0], zero),
                                                   _mm256_unpackhi_epi8(l[1], zero)));
      }
    }
    store32(sums + d, s0);
    store32(sums + d + 16, s1);
    if constexpr (kWinner) {
      winner.add<kEdge>(s0, lanes_lo);
      winner.add<kEdge>(s1, lanes_hi);
      lanes_lo = _mm256_add_epi16(lanes_lo, _mm256_set1_epi16(32));
      lanes_hi = _mm256_add_epi16(lanes_hi, _mm256_set1_epi16(32));
    }
  }
  __m128i least16[2];
  for (int j = 0; j < 2; ++j)
    least16[j] =
        _mm_min_epu8(_mm256_castsi256_si128(least[j]), _mm256_extracti128_si256(least[j], 1));
  if (d < nd) {
    const __m128i c = load16(cost + d);
    const __m128i p1_16 = _mm256_castsi256_si128(vp1);
    const __m128i zero16 = _mm_setzero_si128();
    __m128i s0, s1;
    if constexpr (kFirst == 0) {
      const __m128i back = load16(back_path + d);
      s0 = _mm_unpacklo_epi8(back, zero16);
      s1 = _mm_unpackhi_epi8(back, zero16);
    } else {
      s0 = _mm_loadu_si128(reinterpret_cast<const __m128i*>(sums + d));
      s1 = _mm_loadu_si128(reinterpret_cast<const __m128i*>(sums + d + 8));
    }
    for (int j = 0; j < 2; ++j) {
      const std::uint8_t* prev = prev_path[j] + d;
      const __m128i same = load16(prev);
      const __m128i above = _mm_add_epi8(load16(prev + 1), p1_16);
      const __m128i below16 = _mm_add_epi8(_mm256_castsi256_si128(below[j]), p1_16);
      const __m128i best = _mm_min_epu8(_mm_min_epu8(same, below16),
                                        _mm_min_epu8(above, _mm256_castsi256_si128(jump[j])));
      const __m128i l = _mm_add_epi8(c, _mm_sub_epi8(best, _mm256_castsi256_si128(vm[j])));
      store16(out_path[j] + d, l);
      least16[j] = _mm_min_epu8(least16[j], l);
      s0 = _mm_add_epi16(s0, _mm_unpacklo_epi8(l, zero16));
      s1 = _mm_add_epi16(s1, _mm_unpackhi_epi8(l, zero16));
    }
    store16(sums + d, s0);
    store16(sums + d + 8, s1);
    if constexpr (kWinner) {
      const __m256i lanes =
          _mm256_add_epi16(_mm256_set1_epi16(static_cast<short>(d)),
                           _mm256_setr_epi16(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15));
      winner.add<kEdge>(_mm256_set_m128i(s1, s0), lanes);
    }
  }
  for (int j = 0; j < 2; ++j)
    f.least[kFirst + j] = hmin_u8(least16[j]);
  if constexpr (kWinner) {
    Winner w = winner.result(f.unique_scale);
    w.below = w.best > 0 ? sums[sum_index(w.best - 1, nd)] : 0;
    w.above = w.best + 1 < nd ? sums[sum_index(w.best + 1, nd)] : 0;
    f.winner = w;
  }
}

template <bool kEdge, bool kPairs>
void forward_paths(ForwardPixel& f, __m256i vp1, std::uint16_t* sums, int nd) {
  if (f.paths == 2) {
    two_paths<0, true, kEdge, kPairs>(f, vp1, sums, nd);
  } else {
    two_paths<0, false, false, kPairs>(f, vp1, sums, nd);
    two_paths<2, true, kEdge, kPairs>(f, vp1, sums, nd);
  }
}

void forward_avx2(ForwardPixel& f, int p1, std::uint16_t* sums, int nd) {
  const __m256i vp1 = _mm256_set1_epi8(static_cast<char>(p1));
  const bool edge = f.searchable < nd;
  if (f.next_c != nullptr)
    f.next_least = path_step(f.next_c, f.next_prev, f.next_m, p1, f.next_p2, f.next_out, nd);
  if (f.pairs_fit_bytes) {
    if (edge)
      forward_paths<true, true>(f, vp1, sums, nd);
    else
      forward_paths<false, true>(f, vp1, sums, nd);
  } else {
    if (edge)
      forward_paths<true, false>(f, vp1, sums, nd);
    else
      forward_paths<false, false>(f, vp1, sums, nd);
  }
  _mm256_zeroupper();
}

}  // namespace traverse::perception::sgm
