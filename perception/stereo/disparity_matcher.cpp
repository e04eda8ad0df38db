#include "perception/stereo/disparity_matcher.hpp"
#include "perception/stereo/carve.hpp"

#include <algorithm>
#include <cstring>
#include <new>

#include "perception/stereo/sad_simd.hpp"

namespace traverse::perception {

namespace {

// Running SAD sums live in uint16. The arithmetic is modular, so adding the entering row and
// subtracting the leaving one is exact as long as every true sum fits: max SAD = 2 * cap *
// window^2.
constexpr int kMaxCost = 65535;

// The scalar kernels are the reference: keep GCC from vectorising them behind our back, so the
// two kernels really are two implementations and the benchmark compares them fairly.
#if defined(__GNUC__) && !defined(__clang__)
#define TRAVERSE_SCALAR_KERNEL __attribute__((optimize("no-tree-vectorize")))
#else
#define TRAVERSE_SCALAR_KERNEL
#endif

inline std::uint16_t abs_diff(std::uint8_t a, std::uint8_t b) {
  return static_cast<std::uint16_t>(a > b ? a - b : b - a);
}

// Winner search over one pixel's costs: the first disparity of least cost, and the least cost
// outside best - 1 .. best + 1 (for the uniqueness filter). Both kernels return the same values.
struct Winner {
  int best = 0;
  int cost = 0;
  int runner_up = 0;
};

// Right rows are stored reversed, so that the pixel x - min_d - d of row r is
// r_rev[(width - 1 + min_d - x) + d]: ascending in d, which is what the vector kernel wants.
TRAVERSE_SCALAR_KERNEL void add_row_scalar(std::uint16_t* __restrict sums,
                                           const std::uint8_t* __restrict l,
                                           const std::uint8_t* __restrict r_rev, int r_base,
                                           int x_begin, int x_end, int nd) {
  for (int x = x_begin; x < x_end; ++x) {
    std::uint16_t* s = sums + static_cast<std::ptrdiff_t>(x) * nd;
    const std::uint8_t* r = r_rev + (r_base - x);
    const std::uint8_t lv = l[x];
    for (int d = 0; d < nd; ++d)
      s[d] = static_cast<std::uint16_t>(s[d] + abs_diff(lv, r[d]));
  }
}

TRAVERSE_SCALAR_KERNEL void update_row_scalar(std::uint16_t* __restrict sums,
                                              const std::uint8_t* __restrict l_in,
                                              const std::uint8_t* __restrict r_in,
                                              const std::uint8_t* __restrict l_out,
                                              const std::uint8_t* __restrict r_out, int r_base,
                                              int x_begin, int x_end, int nd) {
  for (int x = x_begin; x < x_end; ++x) {
    std::uint16_t* s = sums + static_cast<std::ptrdiff_t>(x) * nd;
    const std::uint8_t* ri = r_in + (r_base - x);
    const std::uint8_t* ro = r_out + (r_base - x);
    const std::uint8_t li = l_in[x];
    const std::uint8_t lo = l_out[x];
    for (int d = 0; d < nd; ++d)
      s[d] = static_cast<std::uint16_t>(s[d] + abs_diff(li, ri[d]) - abs_diff(lo, ro[d]));
  }
}

TRAVERSE_SCALAR_KERNEL void window_costs_scalar(std::uint16_t* __restrict costs,
                                                const std::uint16_t* __restrict sums, int x_lo,
                                                int x_hi, int radius, int nd) {
  std::uint16_t* c = costs + static_cast<std::ptrdiff_t>(x_lo) * nd;
  for (int d = 0; d < nd; ++d)
    c[d] = 0;
  for (int k = x_lo - radius; k <= x_lo + radius; ++k) {
    const std::uint16_t* s = sums + static_cast<std::ptrdiff_t>(k) * nd;
    for (int d = 0; d < nd; ++d)
      c[d] = static_cast<std::uint16_t>(c[d] + s[d]);
  }
  for (int x = x_lo + 1; x < x_hi; ++x) {
    std::uint16_t* cx = costs + static_cast<std::ptrdiff_t>(x) * nd;
    const std::uint16_t* prev = cx - nd;
    const std::uint16_t* in = sums + static_cast<std::ptrdiff_t>(x + radius) * nd;
    const std::uint16_t* out = sums + static_cast<std::ptrdiff_t>(x - radius - 1) * nd;
    for (int d = 0; d < nd; ++d)
      cx[d] = static_cast<std::uint16_t>(prev[d] + in[d] - out[d]);
  }
}

// The vector kernels: 16 disparities per step (two 8-lane 16-bit vectors; SSE2 on x86-64, NEON
// on aarch64, sad_simd.hpp). Absolute differences are taken on bytes, 16 at a time, then widened.
using simd::I16x8;
using simd::U16x8;
using simd::U8x16;
constexpr int kStep = 16;
constexpr I16x8 kIota = {0, 1, 2, 3, 4, 5, 6, 7};

// The vector kernel keeps window costs biased by 0x8000 and reads them as int16, so that SSE2's
// signed min and compare (it has no unsigned 16-bit ones) order them as the unsigned costs. The
// bias survives the modular running sums, so only the first window of a row adds it.
constexpr std::uint16_t kBias = 0x8000;
inline int unbias(std::int16_t v) {
  return static_cast<std::uint16_t>(v) ^ kBias;
}
inline I16x8 as_i16(U16x8 v) {
  return reinterpret_cast<I16x8>(v);
}
inline U16x8 as_u16(I16x8 v) {
  return reinterpret_cast<U16x8>(v);
}

void add_row_vector(std::uint16_t* __restrict sums, const std::uint8_t* __restrict l,
                    const std::uint8_t* __restrict r_rev, int r_base, int x_begin, int x_end,
                    int nd) {
  for (int x = x_begin; x < x_end; ++x) {
    std::uint16_t* s = sums + static_cast<std::ptrdiff_t>(x) * nd;
    const std::uint8_t* r = r_rev + (r_base - x);
    const U8x16 lv = simd::splat_u8(l[x]);
    for (int d = 0; d < nd; d += kStep) {
      const U8x16 a = simd::abs_diff(lv, simd::load_u8x16(r + d));
      simd::store(s + d, simd::load_u16x8(s + d) + simd::widen_lo(a));
      simd::store(s + d + 8, simd::load_u16x8(s + d + 8) + simd::widen_hi(a));
    }
  }
}

void update_row_vector(std::uint16_t* __restrict sums, const std::uint8_t* __restrict l_in,
                       const std::uint8_t* __restrict r_in, const std::uint8_t* __restrict l_out,
                       const std::uint8_t* __restrict r_out, int r_base, int x_begin, int x_end,
                       int nd) {
  for (int x = x_begin; x < x_end; ++x) {
    std::uint16_t* s = sums + static_cast<std::ptrdiff_t>(x) * nd;
    const std::uint8_t* ri = r_in + (r_base - x);
    const std::uint8_t* ro = r_out + (r_base - x);
    const U8x16 li = simd::splat_u8(l_in[x]);
    const U8x16 lo = simd::splat_u8(l_out[x]);
    for (int d = 0; d < nd; d += kStep) {
      const U8x16 a = simd::abs_diff(li, simd::load_u8x16(ri + d));
      const U8x16 b = simd::abs_diff(lo, simd::load_u8x16(ro + d));
      simd::store(s + d, simd::load_u16x8(s + d) + simd::widen_lo(a) - simd::widen_lo(b));
      simd::store(s + d + 8, simd::load_u16x8(s + d + 8) + simd::widen_hi(a) - simd::widen_hi(b));
    }
  }
}

// One left pixel's step of the fused row pass: brings the column sum of column x + r up to this
// row (kUpdate), slides the window cost along the row by one column, folds the costs into the
// right image's winners (kRight: only when the left-right check is on) and returns the least
// cost (biased). `cost` holds the previous pixel's window costs and receives this one's.
template <bool kUpdate, bool kRight>
inline int cost_step(std::uint16_t* __restrict s_in, const std::uint16_t* __restrict s_out,
                     const std::uint8_t* __restrict ri, const std::uint8_t* __restrict ro,
                     std::uint8_t l_in, std::uint8_t l_out, std::int16_t* __restrict cost,
                     std::uint16_t* __restrict right_cost, std::uint16_t* __restrict right_d,
                     int nd) {
  const U8x16 li = simd::splat_u8(l_in);
  const U8x16 lo = simd::splat_u8(l_out);
  I16x8 lane_min = simd::splat_i16(0x7FFF);
  [[maybe_unused]] I16x8 idx = kIota;
  for (int d = 0; d < nd; d += kStep) {
    U16x8 s0 = simd::load_u16x8(s_in + d);
    U16x8 s1 = simd::load_u16x8(s_in + d + 8);
    if constexpr (kUpdate) {
      const U8x16 a = simd::abs_diff(li, simd::load_u8x16(ri + d));
      const U8x16 b = simd::abs_diff(lo, simd::load_u8x16(ro + d));
      s0 += simd::widen_lo(a) - simd::widen_lo(b);
      s1 += simd::widen_hi(a) - simd::widen_hi(b);
      simd::store(s_in + d, s0);
      simd::store(s_in + d + 8, s1);
    }
    const I16x8 c0 = simd::load_i16x8(cost + d) + as_i16(s0 - simd::load_u16x8(s_out + d));
    const I16x8 c1 = simd::load_i16x8(cost + d + 8) + as_i16(s1 - simd::load_u16x8(s_out + d + 8));
    simd::store(cost + d, c0);
    simd::store(cost + d + 8, c1);
    lane_min = simd::min_i16(lane_min, simd::min_i16(c0, c1));
    if constexpr (kRight) {
      // Right pixel x - min_d - d sees this pixel at disparity d; strict "less" keeps the smallest
      // disparity on ties, as the scalar kernel does.
      const I16x8 b0 = as_i16(simd::load_u16x8(right_cost + d));
      const I16x8 b1 = as_i16(simd::load_u16x8(right_cost + d + 8));
      simd::store(right_cost + d, as_u16(simd::min_i16(c0, b0)));
      simd::store(right_cost + d + 8, as_u16(simd::min_i16(c1, b1)));
      const I16x8 idx1 = idx + 8;
      const I16x8 d0 = as_i16(simd::load_u16x8(right_d + d));
      const I16x8 d1 = as_i16(simd::load_u16x8(right_d + d + 8));
      simd::store(right_d + d, as_u16(c0 < b0 ? idx : d0));
      simd::store(right_d + d + 8, as_u16(c1 < b1 ? idx1 : d1));
      idx += kStep;
    }
  }
  return simd::horizontal_min(lane_min);
}

// The first disparity of least cost, and whether every disparity other than it and its two
// neighbours costs more than best * unique_scale / 100 (the scalar kernel's runner-up test, as a
// threshold on the costs). One pass gathers both as bit sets over the disparities, so there are
// no data-dependent branches per lane. `cost` is biased.
inline Winner winner_vector(const std::int16_t* __restrict cost, int least, int unique_scale,
                            int nd, bool& unique) {
  Winner w{0, unbias(static_cast<std::int16_t>(least)), 0};
  // c * 100 <= best * scale  <=>  c <= floor(best * scale / 100); all costs fit 16 bits.
  const int limit = std::min(kMaxCost, w.cost * unique_scale / 100);
  const I16x8 lv = simd::splat_i16(static_cast<std::int16_t>(least));
  const I16x8 tv = simd::splat_i16(static_cast<std::int16_t>(limit ^ kBias));
  std::uint64_t equal[4] = {0, 0, 0, 0};  // up to 256 disparities
  std::uint64_t close[4] = {0, 0, 0, 0};
  for (int d = 0; d < nd; d += kStep) {
    const I16x8 c0 = simd::load_i16x8(cost + d);
    const I16x8 c1 = simd::load_i16x8(cost + d + 8);
    const int word = d >> 6;
    const int shift = d & 63;
    equal[word] |= static_cast<std::uint64_t>(simd::mask_bits(c0 == lv, c1 == lv)) << shift;
    close[word] |= static_cast<std::uint64_t>(simd::mask_bits(c0 <= tv, c1 <= tv)) << shift;
  }
  int word = 0;
  while (equal[word] == 0)  // the least cost is in some lane
    ++word;
  w.best = word * 64 + __builtin_ctzll(equal[word]);
  for (int k = std::max(0, w.best - 1); k <= std::min(nd - 1, w.best + 1); ++k)
    close[k >> 6] &= ~(std::uint64_t{1} << (k & 63));
  unique = (close[0] | close[1] | close[2] | close[3]) == 0;
  return w;
}

TRAVERSE_SCALAR_KERNEL Winner winner_scalar(const std::uint16_t* __restrict c, int nd) {
  Winner w{0, c[0], 0xFFFF};
  for (int d = 1; d < nd; ++d) {
    if (c[d] < w.cost) {
      w.cost = c[d];
      w.best = d;
    }
  }
  for (int d = 0; d < nd; ++d) {
    if ((d < w.best - 1 || d > w.best + 1) && c[d] < w.runner_up)
      w.runner_up = c[d];
  }
  return w;
}

// Right winners: right pixel xr = x - min_d - d is stored at (width - 1 - x + min_d) + d.
// Strict "less" keeps the first left pixel, i.e. the smallest disparity, on ties.
TRAVERSE_SCALAR_KERNEL void right_winners_scalar(const std::uint16_t* __restrict c,
                                                 std::uint16_t* __restrict best_cost,
                                                 std::uint16_t* __restrict best_d, int nd) {
  for (int d = 0; d < nd; ++d) {
    if (c[d] < best_cost[d]) {
      best_cost[d] = c[d];
      best_d[d] = static_cast<std::uint16_t>(d);
    }
  }
}

// Rounds num / den to the nearest integer, halves away from zero; den > 0.
inline int round_div(int num, int den) {
  return num >= 0 ? (2 * num + den) / (2 * den) : -((-2 * num + den) / (2 * den));
}

// One row of the prefilter; the image's first and last columns and rows repeat outwards.
TRAVERSE_SCALAR_KERNEL void prefilter_row_scalar(const std::uint8_t* __restrict up,
                                                 const std::uint8_t* __restrict mid,
                                                 const std::uint8_t* __restrict down,
                                                 std::uint8_t* __restrict o, int w, int cap) {
  for (int x = 0; x < w; ++x) {
    const int xl = x > 0 ? x - 1 : 0;
    const int xr = x + 1 < w ? x + 1 : x;
    const int s = (up[xr] + 2 * mid[xr] + down[xr]) - (up[xl] + 2 * mid[xl] + down[xl]);
    o[x] = static_cast<std::uint8_t>(std::clamp(s, -cap, cap) + cap);
  }
}

// The same integer arithmetic, 16 pixels at a time inside the row; the scalar loop does the ends.
void prefilter_row_vector(const std::uint8_t* __restrict up, const std::uint8_t* __restrict mid,
                          const std::uint8_t* __restrict down, std::uint8_t* __restrict o, int w,
                          int cap) {
  const I16x8 lo = simd::splat_i16(static_cast<std::int16_t>(-cap));
  const I16x8 hi = simd::splat_i16(static_cast<std::int16_t>(cap));
  auto column = [&](int at, bool high) {
    const U8x16 u = simd::load_u8x16(up + at);
    const U8x16 m = simd::load_u8x16(mid + at);
    const U8x16 d = simd::load_u8x16(down + at);
    const U16x8 sum = high ? simd::widen_hi(u) + 2 * simd::widen_hi(m) + simd::widen_hi(d)
                           : simd::widen_lo(u) + 2 * simd::widen_lo(m) + simd::widen_lo(d);
    return as_i16(sum);
  };
  int x = 1;
  for (; x + 1 + kStep <= w; x += kStep) {
    const I16x8 s0 = column(x + 1, false) - column(x - 1, false);
    const I16x8 s1 = column(x + 1, true) - column(x - 1, true);
    const I16x8 v0 = simd::min_i16(simd::max_i16(s0, lo), hi) + hi;
    const I16x8 v1 = simd::min_i16(simd::max_i16(s1, lo), hi) + hi;
    simd::store(o + x, simd::narrow_u8(v0, v1));
  }
  // The ends: column 0 is its own left neighbour, column w - 1 its own right one.
  auto pixel = [&](int at) {
    const int xl = at > 0 ? at - 1 : 0;
    const int xr = at + 1 < w ? at + 1 : at;
    const int s = (up[xr] + 2 * mid[xr] + down[xr]) - (up[xl] + 2 * mid[xl] + down[xl]);
    return static_cast<std::uint8_t>(std::clamp(s, -cap, cap) + cap);
  };
  o[0] = pixel(0);
  for (; x < w; ++x)
    o[x] = pixel(x);
}

}  // namespace

const char* check_matcher_params(const MatcherParams& p) {
  if (p.min_disparity < 0 || p.min_disparity > 1024)
    return "min_disparity must be in 0..1024";
  if (p.num_disparities < 16 || p.num_disparities > 256 || p.num_disparities % 16 != 0)
    return "num_disparities must be a multiple of 16 in 16..256";
  if (p.window_size < 5 || p.window_size > 21 || p.window_size % 2 == 0)
    return "window_size must be odd, 5..21";
  if (p.prefilter_cap < 1 || p.prefilter_cap > 63)
    return "prefilter_cap must be in 1..63";
  if (2 * p.prefilter_cap * p.window_size * p.window_size > kMaxCost)
    return "2 * prefilter_cap * window_size^2 must not exceed 65535 (16-bit costs)";
  if (p.texture_threshold < 0)
    return "texture_threshold must not be negative";
  if (p.uniqueness_ratio < 0 || p.uniqueness_ratio > 100)
    return "uniqueness_ratio must be in 0..100";
  if (p.lr_max_diff < -1 || p.lr_max_diff > 256)
    return "lr_max_diff must be in -1..256";
  if (p.sgm_p1 < 1 || p.sgm_p1 > 50)
    return "sgm_p1 must be in 1..50";
  if (p.sgm_p2 < p.sgm_p1 || p.sgm_p2 > 115)
    return "sgm_p2 must be in sgm_p1..115 (8-bit path costs)";
  if (p.sgm_p2_gradient < 0 || p.sgm_p2_gradient > 255)
    return "sgm_p2_gradient must be in 0..255";
  if (p.sgm_speckle_window < 0 || p.sgm_speckle_window > 1'000'000)
    return "sgm_speckle_window must be in 0..1000000";
  if (p.sgm_speckle_range < 0 || p.sgm_speckle_range > 16)
    return "sgm_speckle_range must be in 0..16";
  if (p.sgm_paths != 3 && p.sgm_paths != 5)
    return "sgm_paths must be 3 or 5";
  return nullptr;
}

const char* to_string(MatchStatus status) {
  switch (status) {
    case MatchStatus::kOk:
      return "ok";
    case MatchStatus::kNotReady:
      return "matcher not ready";
    case MatchStatus::kSizeMismatch:
      return "image size differs from the matcher's";
  }
  return "?";
}

DisparityMatcher::DisparityMatcher(int width, int height, const MatcherParams& params)
    : width_(width), height_(height), params_(params) {
  why_ = check_matcher_params(params);
  if (why_ != nullptr)
    return;
  if (width <= 0 || height <= 0 || width > 8192 || height > 8192) {
    why_ = "image size must be 1..8192 in each direction";
    return;
  }
  radius_ = params.window_size / 2;
  x_lo_ = params.min_disparity + params.num_disparities - 1 + radius_;
  x_hi_ = width - radius_;
  if (x_lo_ >= x_hi_ || height < params.window_size) {
    why_ = "image too small for the window and disparity range";
    return;
  }
  right_stride_ = width;
  const auto w = static_cast<std::size_t>(width);
  const auto h = static_cast<std::size_t>(height);
  const auto nd = static_cast<std::size_t>(params.num_disparities);
  auto rounded = [](std::size_t b) { return (b + 63) / 64 * 64; };
  bytes_ = rounded(w * h) * 2 + rounded(w * nd * 2) * 2 + rounded(w * 4) * 2 + rounded(w * 2) * 4 +
           rounded(nd * 2) * 2 + rounded(w) + 64;
  memory_.reset(new (std::nothrow) std::uint8_t[bytes_]);
  if (!memory_) {
    why_ = "out of memory";
    return;
  }
  std::memset(memory_.get(), 0, bytes_);
  auto base = reinterpret_cast<std::uintptr_t>(memory_.get());
  std::uint8_t* cursor = memory_.get() + ((64 - base % 64) % 64);
  left_pre_ = carve<std::uint8_t>(cursor, w * h);
  right_pre_ = carve<std::uint8_t>(cursor, w * h);
  column_sums_ = carve<std::uint16_t>(cursor, w * nd);
  costs_ = carve<std::uint16_t>(cursor, w * nd);
  texture_columns_ = carve<std::int32_t>(cursor, w);
  texture_ = carve<std::int32_t>(cursor, w);
  right_best_cost_ = carve<std::uint16_t>(cursor, w);
  right_best_d_ = carve<std::uint16_t>(cursor, w);
  row_cost_ = carve<std::int16_t>(cursor, nd);
  zero_column_ = carve<std::uint16_t>(cursor, nd);
  prefilter_row_ = carve<std::uint8_t>(cursor, w);
  left_best_ = carve<std::int16_t>(cursor, w);
  left_value_ = carve<std::int16_t>(cursor, w);
}

DisparityMatcher::~DisparityMatcher() = default;

// x-Sobel clipped to +-cap and offset by cap (StereoBM's XSOBEL prefilter). Chosen over a
// Laplacian of Gaussian because it is a 3x3 integer kernel (cheap on the boards, exact), it
// removes the brightness offset between the two cameras, and it responds to the vertical edges
// that carry horizontal disparity; the clip keeps a few strong edges from dominating the SAD.
void DisparityMatcher::prefilter(const GreyView& image, std::uint8_t* out, int out_stride,
                                 bool reversed) const {
  const int cap = params_.prefilter_cap;
  const int w = width_;
  const bool vec = params_.kernel == MatcherKernel::kVector;
  for (int y = 0; y < height_; ++y) {
    const std::uint8_t* up = image.row(y > 0 ? y - 1 : 0);
    const std::uint8_t* mid = image.row(y);
    const std::uint8_t* down = image.row(y + 1 < height_ ? y + 1 : y);
    std::uint8_t* o = reversed ? prefilter_row_ : out + static_cast<std::ptrdiff_t>(y) * out_stride;
    if (vec)
      prefilter_row_vector(up, mid, down, o, w, cap);
    else
      prefilter_row_scalar(up, mid, down, o, w, cap);
    if (reversed) {
      std::uint8_t* row = out + static_cast<std::ptrdiff_t>(y) * out_stride;
      for (int i = 0; i < w; ++i)
        row[w - 1 - i] = o[i];
    }
  }
}

void DisparityMatcher::texture_row(int y, bool first) {
  const int cap = params_.prefilter_cap;
  const int r = radius_;
  auto tex = [&](int row, int x) {
    const int v = left_pre_[static_cast<std::ptrdiff_t>(row) * width_ + x] - cap;
    return v < 0 ? -v : v;
  };
  if (first) {
    for (int x = 0; x < width_; ++x) {
      int sum = 0;
      for (int k = y - r; k <= y + r; ++k)
        sum += tex(k, x);
      texture_columns_[x] = sum;
    }
  } else {
    for (int x = 0; x < width_; ++x)
      texture_columns_[x] += tex(y + r, x) - tex(y - r - 1, x);
  }
  int sum = 0;
  for (int k = x_lo_ - r; k <= x_lo_ + r; ++k)
    sum += texture_columns_[k];
  texture_[x_lo_] = sum;
  for (int x = x_lo_ + 1; x < x_hi_; ++x)
    texture_[x] = texture_[x - 1] + texture_columns_[x + r] - texture_columns_[x - r - 1];
}

// The scalar kernel's row: column sums, then window costs for the whole row, then selection.
void DisparityMatcher::cost_row(int y, bool first) {
  const int nd = params_.num_disparities;
  const int r = radius_;
  const int r_base = width_ - 1 + params_.min_disparity;
  const int x_begin = x_lo_ - r;
  auto left_row = [&](int row) { return left_pre_ + static_cast<std::ptrdiff_t>(row) * width_; };
  auto right_row = [&](int row) {
    return right_pre_ + static_cast<std::ptrdiff_t>(row) * right_stride_;
  };
  if (first) {
    std::memset(column_sums_, 0, sizeof(std::uint16_t) * static_cast<std::size_t>(width_) * nd);
    for (int k = y - r; k <= y + r; ++k)
      add_row_scalar(column_sums_, left_row(k), right_row(k), r_base, x_begin, width_, nd);
  } else {
    const int in = y + r;
    const int out = y - r - 1;
    update_row_scalar(column_sums_, left_row(in), right_row(in), left_row(out), right_row(out),
                      r_base, x_begin, width_, nd);
  }
  window_costs_scalar(costs_, column_sums_, x_lo_, x_hi_, r, nd);
}

// Column sums over the first window of rows, for the vector kernel.
void DisparityMatcher::first_sums_vector(int y) {
  const int nd = params_.num_disparities;
  const int r = radius_;
  const int r_base = width_ - 1 + params_.min_disparity;
  std::memset(column_sums_, 0, sizeof(std::uint16_t) * static_cast<std::size_t>(width_) * nd);
  for (int k = y - r; k <= y + r; ++k) {
    add_row_vector(column_sums_, left_pre_ + static_cast<std::ptrdiff_t>(k) * width_,
                   right_pre_ + static_cast<std::ptrdiff_t>(k) * right_stride_, r_base, x_lo_ - r,
                   width_, nd);
  }
}

// The vector kernel's row: one pass over the pixels that updates the column sums, slides the
// window cost, feeds the right image's winners and picks the left winner, so each pixel's
// disparities are touched once from memory; the left-right check follows once the row's right
// winners are final.
template <bool kUpdate, bool kRight>
void DisparityMatcher::vector_row(int y, DisparityView out, MatchStats& stats) {
  const int nd = params_.num_disparities;
  const int r = radius_;
  const int min_d = params_.min_disparity;
  const int r_base = width_ - 1 + min_d;
  const std::uint8_t* l_in = left_pre_ + static_cast<std::ptrdiff_t>(y + r) * width_;
  const std::uint8_t* r_in = right_pre_ + static_cast<std::ptrdiff_t>(y + r) * right_stride_;
  // The first row has no row leaving the window: any row will do there, it is not read.
  const std::uint8_t* l_out =
      left_pre_ + static_cast<std::ptrdiff_t>(y - r - 1 + !kUpdate) * width_;
  const std::uint8_t* r_out =
      right_pre_ + static_cast<std::ptrdiff_t>(y - r - 1 + !kUpdate) * right_stride_;
  auto sums_at = [&](int x) { return column_sums_ + static_cast<std::ptrdiff_t>(x) * nd; };

  // The first window of the row, but for its rightmost column (added by the first step).
  if constexpr (kUpdate)
    update_row_vector(column_sums_, l_in, r_in, l_out, r_out, r_base, x_lo_ - r, x_lo_ + r, nd);
  for (int d = 0; d < nd; d += simd::kLanes16) {
    U16x8 acc = U16x8{} + kBias;
    for (int k = x_lo_ - r; k < x_lo_ + r; ++k)
      acc += simd::load_u16x8(sums_at(k) + d);
    simd::store(row_cost_ + d, as_i16(acc));
  }
  if constexpr (kRight) {
    std::fill(right_best_cost_, right_best_cost_ + width_, std::uint16_t{0x7FFF});  // largest
    std::fill(right_best_d_, right_best_d_ + width_, std::uint16_t{0xFFFF});
  }

  const int texture_min = params_.texture_threshold;
  const int unique_scale = 100 + params_.uniqueness_ratio;
  for (int x = x_lo_; x < x_hi_; ++x) {
    const int xi = x + r;
    const std::uint16_t* s_out = x == x_lo_ ? zero_column_ : sums_at(x - r - 1);
    const int base = width_ - 1 - x + min_d;
    const int least = cost_step<kUpdate, kRight>(
        sums_at(xi), s_out, r_in + (r_base - xi), r_out + (r_base - xi), l_in[xi], l_out[xi],
        row_cost_, right_best_cost_ + base, right_best_d_ + base, nd);
    if (texture_[x] < texture_min) {
      left_best_[x] = kLowTexture;
      continue;
    }
    bool unique = false;
    const Winner w = winner_vector(row_cost_, least, unique_scale, nd, unique);
    if (!unique) {
      left_best_[x] = kNotUnique;
      continue;
    }
    left_best_[x] = static_cast<std::int16_t>(w.best);
    left_value_[x] = static_cast<std::int16_t>(
        refine(w.best, w.cost, w.best > 0 ? unbias(row_cost_[w.best - 1]) : 0,
               w.best < nd - 1 ? unbias(row_cost_[w.best + 1]) : 0));
  }
  finish_row(y, out, stats);
}

// Sub-pixel value (scaled by kDisparityScale) of a winner and its neighbours' costs.
int DisparityMatcher::refine(int best, int best_cost, int cm, int cp) const {
  int value = (params_.min_disparity + best) * kDisparityScale;
  if (params_.subpixel != SubpixelFit::kNone && best > 0 && best < params_.num_disparities - 1) {
    // Both fits put the vertex within half a pixel of the best disparity. SAD near its minimum
    // is V-shaped (linear in the shift), which the equiangular fit models exactly; a parabola
    // pulls estimates towards whole pixels ("pixel locking").
    const int den = params_.subpixel == SubpixelFit::kEquiangular
                        ? 2 * (std::max(cm, cp) - best_cost)
                        : 2 * (cm + cp - 2 * best_cost);
    if (den > 0)
      value += std::clamp(round_div(kDisparityScale * (cm - cp), den), -kDisparityScale / 2,
                          kDisparityScale / 2);
  }
  return value;
}

// Counts the rejections, applies the left-right check and writes the row.
void DisparityMatcher::finish_row(int y, DisparityView out, MatchStats& stats) {
  const int min_d = params_.min_disparity;
  const bool lr = params_.lr_max_diff >= 0;
  std::int16_t* o = out.row(y);
  for (int x = 0; x < x_lo_; ++x)
    o[x] = kInvalidDisparity;
  for (int x = x_hi_; x < width_; ++x)
    o[x] = kInvalidDisparity;
  for (int x = x_lo_; x < x_hi_; ++x) {
    const int best = left_best_[x];
    o[x] = kInvalidDisparity;
    if (best == kLowTexture) {
      ++stats.low_texture;
      continue;
    }
    if (best == kNotUnique) {
      ++stats.not_unique;
      continue;
    }
    if (lr && !lr_consistent(x, min_d, best)) {
      ++stats.lr_inconsistent;
      continue;
    }
    o[x] = left_value_[x];
    ++stats.valid;
  }
}

void DisparityMatcher::select_row(int y, DisparityView out, MatchStats& stats) {
  const int nd = params_.num_disparities;
  const int min_d = params_.min_disparity;
  std::int16_t* o = out.row(y);
  for (int x = 0; x < width_; ++x)
    o[x] = kInvalidDisparity;

  // The right image's own winners, from the same costs: right pixel xr matched left pixel
  // xr + min_d + d.
  const bool lr = params_.lr_max_diff >= 0;
  if (lr) {
    for (int x = 0; x < width_; ++x) {
      right_best_cost_[x] = 0xFFFF;
      right_best_d_[x] = 0xFFFF;
    }
    for (int x = x_lo_; x < x_hi_; ++x) {
      const std::uint16_t* c = costs_ + static_cast<std::ptrdiff_t>(x) * nd;
      const int base = width_ - 1 - x + min_d;
      right_winners_scalar(c, right_best_cost_ + base, right_best_d_ + base, nd);
    }
  }

  const int texture_min = params_.texture_threshold;
  const int unique_scale = 100 + params_.uniqueness_ratio;
  for (int x = x_lo_; x < x_hi_; ++x) {
    if (texture_[x] < texture_min) {
      ++stats.low_texture;
      continue;
    }
    const std::uint16_t* c = costs_ + static_cast<std::ptrdiff_t>(x) * nd;
    const Winner w = winner_scalar(c, nd);
    const int best = w.best;
    const int best_cost = w.cost;
    // Any disparity other than the best and its neighbours must cost clearly more.
    if (w.runner_up * 100 <= best_cost * unique_scale) {
      ++stats.not_unique;
      continue;
    }
    if (lr && !lr_consistent(x, min_d, best)) {
      ++stats.lr_inconsistent;
      continue;
    }
    const int value =
        refine(best, best_cost, best > 0 ? c[best - 1] : 0, best < nd - 1 ? c[best + 1] : 0);
    o[x] = static_cast<std::int16_t>(value);
    ++stats.valid;
  }
}

MatchStatus DisparityMatcher::match(const GreyView& left, const GreyView& right, DisparityView out,
                                    MatchStats* stats) {
  if (!ready())
    return MatchStatus::kNotReady;
  if (!pair_fits(left, right, out, width_, height_))
    return MatchStatus::kSizeMismatch;
  prefilter(left, left_pre_, width_, false);
  prefilter(right, right_pre_, right_stride_, true);

  MatchStats local;
  const int r = radius_;
  for (int y = 0; y < r; ++y) {
    std::fill(out.row(y), out.row(y) + width_, kInvalidDisparity);
    std::fill(out.row(height_ - 1 - y), out.row(height_ - 1 - y) + width_, kInvalidDisparity);
  }
  const bool vec = params_.kernel == MatcherKernel::kVector;
  for (int y = r; y < height_ - r; ++y) {
    texture_row(y, y == r);
    if (vec) {
      const bool lr = params_.lr_max_diff >= 0;
      if (y == r) {
        first_sums_vector(y);
        lr ? vector_row<false, true>(y, out, local) : vector_row<false, false>(y, out, local);
      } else {
        lr ? vector_row<true, true>(y, out, local) : vector_row<true, false>(y, out, local);
      }
    } else {
      cost_row(y, y == r);
      select_row(y, out, local);
    }
  }
  if (stats != nullptr)
    *stats = local;
  return MatchStatus::kOk;
}

}  // namespace traverse::perception
