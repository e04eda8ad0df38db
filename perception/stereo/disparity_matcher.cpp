#include "perception/stereo/disparity_matcher.hpp"

#include <algorithm>
#include <cstring>
#include <new>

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

// The vector kernels: 8 disparities per operation, the native 128-bit width of SSE2 (the x86-64
// baseline) and NEON. GCC and Clang lower these types to either; a target without SIMD (armhf
// without NEON) still gets correct, scalarised code.
using U16x8 = std::uint16_t __attribute__((vector_size(16)));
using U8x8 = std::uint8_t __attribute__((vector_size(8)));
constexpr int kLanes = 8;

inline U16x8 load_u16(const std::uint16_t* p) {
  U16x8 v;
  std::memcpy(&v, p, sizeof(v));
  return v;
}
inline void store_u16(std::uint16_t* p, U16x8 v) {
  std::memcpy(p, &v, sizeof(v));
}
inline U16x8 load_widen(const std::uint8_t* p) {
  U8x8 v;
  std::memcpy(&v, p, sizeof(v));
  return __builtin_convertvector(v, U16x8);
}
inline U16x8 abs_diff(U16x8 a, U16x8 b) {
  return a > b ? a - b : b - a;
}

void add_row_vector(std::uint16_t* __restrict sums, const std::uint8_t* __restrict l,
                    const std::uint8_t* __restrict r_rev, int r_base, int x_begin, int x_end,
                    int nd) {
  for (int x = x_begin; x < x_end; ++x) {
    std::uint16_t* s = sums + static_cast<std::ptrdiff_t>(x) * nd;
    const std::uint8_t* r = r_rev + (r_base - x);
    const U16x8 lv = U16x8{} + static_cast<std::uint16_t>(l[x]);
    for (int d = 0; d < nd; d += kLanes)
      store_u16(s + d, load_u16(s + d) + abs_diff(lv, load_widen(r + d)));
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
    const U16x8 li = U16x8{} + static_cast<std::uint16_t>(l_in[x]);
    const U16x8 lo = U16x8{} + static_cast<std::uint16_t>(l_out[x]);
    for (int d = 0; d < nd; d += kLanes) {
      const U16x8 v =
          load_u16(s + d) + abs_diff(li, load_widen(ri + d)) - abs_diff(lo, load_widen(ro + d));
      store_u16(s + d, v);
    }
  }
}

using I16x8 = std::int16_t __attribute__((vector_size(16)));
constexpr U16x8 kIota = {0, 1, 2, 3, 4, 5, 6, 7};

inline U16x8 min_u16(U16x8 a, U16x8 b) {
  return a < b ? a : b;
}
inline int horizontal_min(U16x8 v) {
  int m = v[0];
  for (int i = 1; i < kLanes; ++i)
    m = v[i] < m ? v[i] : m;
  return m;
}

Winner winner_vector(const std::uint16_t* __restrict c, int nd) {
  U16x8 acc = load_u16(c);
  for (int d = kLanes; d < nd; d += kLanes)
    acc = min_u16(acc, load_u16(c + d));
  Winner w{0, horizontal_min(acc), 0xFFFF};
  while (c[w.best] != w.cost)
    ++w.best;
  // Lanes within one of the best are excluded by setting them to the largest cost.
  const U16x8 lo = U16x8{} + static_cast<std::uint16_t>(w.best > 0 ? w.best - 1 : 0);
  const U16x8 hi = U16x8{} + static_cast<std::uint16_t>(w.best + 1);
  const U16x8 all = U16x8{} + static_cast<std::uint16_t>(0xFFFF);
  U16x8 second = all;
  for (int d = 0; d < nd; d += kLanes) {
    const U16x8 idx = kIota + static_cast<std::uint16_t>(d);
    const U16x8 v = load_u16(c + d);
    second = min_u16(second, (idx >= lo && idx <= hi) ? all : v);
  }
  w.runner_up = horizontal_min(second);
  return w;
}

void right_winners_vector(const std::uint16_t* __restrict c, std::uint16_t* __restrict best_cost,
                          std::uint16_t* __restrict best_d, int nd) {
  for (int d = 0; d < nd; d += kLanes) {
    const U16x8 v = load_u16(c + d);
    const U16x8 b = load_u16(best_cost + d);
    const auto better = v < b;
    store_u16(best_cost + d, better ? v : b);
    store_u16(best_d + d, better ? kIota + static_cast<std::uint16_t>(d) : load_u16(best_d + d));
  }
}

void window_costs_vector(std::uint16_t* __restrict costs, const std::uint16_t* __restrict sums,
                         int x_lo, int x_hi, int radius, int nd) {
  std::uint16_t* c = costs + static_cast<std::ptrdiff_t>(x_lo) * nd;
  for (int d = 0; d < nd; d += kLanes) {
    U16x8 acc = U16x8{};
    for (int k = x_lo - radius; k <= x_lo + radius; ++k)
      acc += load_u16(sums + static_cast<std::ptrdiff_t>(k) * nd + d);
    store_u16(c + d, acc);
  }
  for (int x = x_lo + 1; x < x_hi; ++x) {
    std::uint16_t* cx = costs + static_cast<std::ptrdiff_t>(x) * nd;
    const std::uint16_t* prev = cx - nd;
    const std::uint16_t* in = sums + static_cast<std::ptrdiff_t>(x + radius) * nd;
    const std::uint16_t* out = sums + static_cast<std::ptrdiff_t>(x - radius - 1) * nd;
    for (int d = 0; d < nd; d += kLanes)
      store_u16(cx + d, load_u16(prev + d) + load_u16(in + d) - load_u16(out + d));
  }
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

template <class T>
T* carve(std::uint8_t*& cursor, std::size_t count) {
  T* p = reinterpret_cast<T*>(cursor);
  cursor += (count * sizeof(T) + 63) / 64 * 64;
  return p;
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
  bytes_ =
      rounded(w * h) * 2 + rounded(w * nd * 2) * 2 + rounded(w * 4) * 2 + rounded(w * 2) * 2 + 64;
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
  for (int y = 0; y < height_; ++y) {
    const std::uint8_t* up = image.row(y > 0 ? y - 1 : 0);
    const std::uint8_t* mid = image.row(y);
    const std::uint8_t* down = image.row(y + 1 < height_ ? y + 1 : y);
    std::uint8_t* o = out + static_cast<std::ptrdiff_t>(y) * out_stride;
    for (int x = 0; x < w; ++x) {
      const int xl = x > 0 ? x - 1 : 0;
      const int xr = x + 1 < w ? x + 1 : x;
      const int s = (up[xr] + 2 * mid[xr] + down[xr]) - (up[xl] + 2 * mid[xl] + down[xl]);
      const int v = std::clamp(s, -cap, cap) + cap;
      o[reversed ? w - 1 - x : x] = static_cast<std::uint8_t>(v);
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

void DisparityMatcher::cost_row(int y, bool first) {
  const int nd = params_.num_disparities;
  const int r = radius_;
  const int r_base = width_ - 1 + params_.min_disparity;
  const int x_begin = x_lo_ - r;
  const bool vec = params_.kernel == MatcherKernel::kVector;
  auto left_row = [&](int row) { return left_pre_ + static_cast<std::ptrdiff_t>(row) * width_; };
  auto right_row = [&](int row) {
    return right_pre_ + static_cast<std::ptrdiff_t>(row) * right_stride_;
  };
  if (first) {
    std::memset(column_sums_, 0, sizeof(std::uint16_t) * static_cast<std::size_t>(width_) * nd);
    for (int k = y - r; k <= y + r; ++k) {
      if (vec)
        add_row_vector(column_sums_, left_row(k), right_row(k), r_base, x_begin, width_, nd);
      else
        add_row_scalar(column_sums_, left_row(k), right_row(k), r_base, x_begin, width_, nd);
    }
  } else {
    const int in = y + r;
    const int out = y - r - 1;
    if (vec) {
      update_row_vector(column_sums_, left_row(in), right_row(in), left_row(out), right_row(out),
                        r_base, x_begin, width_, nd);
    } else {
      update_row_scalar(column_sums_, left_row(in), right_row(in), left_row(out), right_row(out),
                        r_base, x_begin, width_, nd);
    }
  }
  if (vec)
    window_costs_vector(costs_, column_sums_, x_lo_, x_hi_, r, nd);
  else
    window_costs_scalar(costs_, column_sums_, x_lo_, x_hi_, r, nd);
}

void DisparityMatcher::select_row(int y, DisparityView out, MatchStats& stats) {
  const int nd = params_.num_disparities;
  const int min_d = params_.min_disparity;
  const bool vec = params_.kernel == MatcherKernel::kVector;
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
      if (vec)
        right_winners_vector(c, right_best_cost_ + base, right_best_d_ + base, nd);
      else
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
    const Winner w = vec ? winner_vector(c, nd) : winner_scalar(c, nd);
    const int best = w.best;
    const int best_cost = w.cost;
    // Any disparity other than the best and its neighbours must cost clearly more.
    if (w.runner_up * 100 <= best_cost * unique_scale) {
      ++stats.not_unique;
      continue;
    }
    if (lr) {
      const int rd = right_best_d_[width_ - 1 - (x - min_d - best)];
      if (rd == 0xFFFF || (rd > best ? rd - best : best - rd) > params_.lr_max_diff) {
        ++stats.lr_inconsistent;
        continue;
      }
    }
    int value = (min_d + best) * kDisparityScale;
    if (params_.subpixel != SubpixelFit::kNone && best > 0 && best < nd - 1) {
      // Both fits put the vertex within half a pixel of the best disparity. SAD near its minimum
      // is V-shaped (linear in the shift), which the equiangular fit models exactly; a parabola
      // pulls estimates towards whole pixels ("pixel locking").
      const int cm = c[best - 1];
      const int cp = c[best + 1];
      const int den = params_.subpixel == SubpixelFit::kEquiangular
                          ? 2 * (std::max(cm, cp) - best_cost)
                          : 2 * (cm + cp - 2 * best_cost);
      if (den > 0)
        value += std::clamp(round_div(kDisparityScale * (cm - cp), den), -kDisparityScale / 2,
                            kDisparityScale / 2);
    }
    o[x] = static_cast<std::int16_t>(value);
    ++stats.valid;
  }
}

MatchStatus DisparityMatcher::match(const GreyView& left, const GreyView& right, DisparityView out,
                                    MatchStats* stats) {
  if (!ready())
    return MatchStatus::kNotReady;
  auto fits = [&](const GreyView& g) {
    return g.data != nullptr && g.width == width_ && g.height == height_ && g.stride >= width_;
  };
  if (!fits(left) || !fits(right) || out.data == nullptr || out.width != width_ ||
      out.height != height_ || out.stride < width_) {
    return MatchStatus::kSizeMismatch;
  }
  prefilter(left, left_pre_, width_, false);
  prefilter(right, right_pre_, right_stride_, true);

  MatchStats local;
  const int r = radius_;
  for (int y = 0; y < r; ++y) {
    std::fill(out.row(y), out.row(y) + width_, kInvalidDisparity);
    std::fill(out.row(height_ - 1 - y), out.row(height_ - 1 - y) + width_, kInvalidDisparity);
  }
  for (int y = r; y < height_ - r; ++y) {
    texture_row(y, y == r);
    cost_row(y, y == r);
    select_row(y, out, local);
  }
  if (stats != nullptr)
    *stats = local;
  return MatchStatus::kOk;
}

}  // namespace traverse::perception
