#include "perception/stereo/sgm_matcher.hpp"
#include "perception/stereo/carve.hpp"

#include <algorithm>
#include <cstring>
#include <new>

#include "perception/stereo/sad_simd.hpp"
#include "perception/stereo/sgm_kernels.hpp"

namespace traverse::perception {

namespace {

// As in disparity_matcher.cpp: the scalar kernel is the reference, so GCC must not vectorise it.
#if defined(__GNUC__) && !defined(__clang__)
#define TRAVERSE_SCALAR_KERNEL __attribute__((optimize("no-tree-vectorize")))
#else
#define TRAVERSE_SCALAR_KERNEL
#endif

using simd::I16x8;
using simd::U16x8;
using simd::U8x16;
constexpr int kStep = 16;
constexpr int kCensusRadius = 2;           // 5x5 window, 24 neighbours
constexpr std::int16_t kOutside = -3;      // left_best_: no disparity can be searched here
constexpr std::uint16_t kNoCost = 0x7FFF;  // larger than any aggregated cost (5 x 139)

inline I16x8 as_i16(U16x8 v) {
  return reinterpret_cast<I16x8>(v);
}
inline U16x8 as_u16(I16x8 v) {
  return reinterpret_cast<U16x8>(v);
}

// The census bits of one pixel: bit b (row-major over the 5x5 window, centre left out) is set
// where that neighbour is darker than the centre. Rows and columns repeat outwards at the edges.
TRAVERSE_SCALAR_KERNEL std::uint32_t census_pixel(const GreyView& image, int x, int y) {
  const std::uint8_t centre = image.row(y)[x];
  std::uint32_t bits = 0;
  int b = 0;
  for (int dy = -kCensusRadius; dy <= kCensusRadius; ++dy) {
    const std::uint8_t* row = image.row(std::clamp(y + dy, 0, image.height - 1));
    for (int dx = -kCensusRadius; dx <= kCensusRadius; ++dx) {
      if (dy == 0 && dx == 0)
        continue;
      const int xx = std::clamp(x + dx, 0, image.width - 1);
      bits |= static_cast<std::uint32_t>(row[xx] < centre) << b;
      ++b;
    }
  }
  return bits;
}

// One row of census bits as three byte planes; the vector body takes 16 pixels per step.
void census_row(const GreyView& image, int y, bool vector, std::uint8_t* p0, std::uint8_t* p1,
                std::uint8_t* p2) {
  const int w = image.width;
  auto scalar_at = [&](int x) {
    const std::uint32_t bits = census_pixel(image, x, y);
    p0[x] = static_cast<std::uint8_t>(bits);
    p1[x] = static_cast<std::uint8_t>(bits >> 8);
    p2[x] = static_cast<std::uint8_t>(bits >> 16);
  };
  int x = 0;
  if (vector && w >= kStep + 2 * kCensusRadius) {
    for (; x < kCensusRadius; ++x)
      scalar_at(x);
    const std::uint8_t* rows[5];
    for (int k = 0; k < 5; ++k)
      rows[k] = image.row(std::clamp(y + k - kCensusRadius, 0, image.height - 1));
    for (; x + kStep + kCensusRadius <= w; x += kStep) {
      const U8x16 centre = simd::load_u8x16(rows[kCensusRadius] + x);
      U8x16 planes[3] = {};
      int b = 0;
      for (int k = 0; k < 5; ++k) {
        for (int dx = -kCensusRadius; dx <= kCensusRadius; ++dx) {
          if (k == kCensusRadius && dx == 0)
            continue;
          const U8x16 n = simd::load_u8x16(rows[k] + x + dx);
          const U8x16 darker = reinterpret_cast<U8x16>(n < centre);
          planes[b >> 3] |= darker & simd::splat_u8(static_cast<std::uint8_t>(1U << (b & 7)));
          ++b;
        }
      }
      simd::store(p0 + x, planes[0]);
      simd::store(p1 + x, planes[1]);
      simd::store(p2 + x, planes[2]);
    }
  }
  for (; x < w; ++x)
    scalar_at(x);
}

// Census costs of one pixel for D disparities: Hamming distance between the left pixel's bits and
// the right pixels' (stored reversed, so disparity d is at r + d).
TRAVERSE_SCALAR_KERNEL void costs_scalar(std::uint8_t* __restrict c, std::uint8_t l0,
                                         std::uint8_t l1, std::uint8_t l2,
                                         const std::uint8_t* __restrict r0,
                                         const std::uint8_t* __restrict r1,
                                         const std::uint8_t* __restrict r2, int nd) {
  for (int d = 0; d < nd; ++d) {
    c[d] =
        static_cast<std::uint8_t>(__builtin_popcount(l0 ^ r0[d]) + __builtin_popcount(l1 ^ r1[d]) +
                                  __builtin_popcount(l2 ^ r2[d]));
  }
}

void costs_vector(std::uint8_t* __restrict c, std::uint8_t l0, std::uint8_t l1, std::uint8_t l2,
                  const std::uint8_t* __restrict r0, const std::uint8_t* __restrict r1,
                  const std::uint8_t* __restrict r2, int nd) {
  const U8x16 a0 = simd::splat_u8(l0), a1 = simd::splat_u8(l1), a2 = simd::splat_u8(l2);
  for (int d = 0; d < nd; d += kStep) {
    const U8x16 h = simd::popcount_u8(a0 ^ simd::load_u8x16(r0 + d)) +
                    simd::popcount_u8(a1 ^ simd::load_u8x16(r1 + d)) +
                    simd::popcount_u8(a2 ^ simd::load_u8x16(r2 + d));
    simd::store(c + d, h);
  }
}

// One step along a path (Hirschmüller 2008, eq. 13): L(p, d) = C(p, d) + min(L(p - r, d),
// L(p - r, d +- 1) + P1, min_k L(p - r, k) + P2) - min_k L(p - r, k). `prev` is the previous
// pixel's D costs, with pads at prev[-1] and prev[D] that exceed any cost once P1 is added; `m`
// their least. Returns the new least. With C <= 24 and P2 <= 115 every term stays below 256.
// `out` may be `prev` (the forward paths update their predecessor's slot in place): each old
// value is read before it is replaced.
TRAVERSE_SCALAR_KERNEL int path_scalar(const std::uint8_t* c, const std::uint8_t* prev, int m,
                                       int p1, int p2, std::uint8_t* out, int nd) {
  int least = 255;
  const int jump = m + p2;
  int below = prev[-1];
  for (int d = 0; d < nd; ++d) {
    const int same = prev[d];
    const int best = std::min(std::min(same, below + p1), std::min(prev[d + 1] + p1, jump));
    const int l = c[d] + best - m;
    out[d] = static_cast<std::uint8_t>(l);
    least = std::min(least, l);
    below = same;
  }
  return least;
}

inline U8x16 path_block(const std::uint8_t* prev, U8x16 c, U8x16 p1, U8x16 jump, U8x16 m) {
  const U8x16 same = simd::load_u8x16(prev);
  const U8x16 below = simd::load_u8x16(prev - 1) + p1;
  const U8x16 above = simd::load_u8x16(prev + 1) + p1;
  return c + (simd::min_u8(simd::min_u8(same, below), simd::min_u8(above, jump)) - m);
}

int path_vector(const std::uint8_t* __restrict c, const std::uint8_t* __restrict prev, int m,
                int p1, int p2, std::uint8_t* __restrict out, int nd) {
  const U8x16 vp1 = simd::splat_u8(static_cast<std::uint8_t>(p1));
  const U8x16 jump = simd::splat_u8(static_cast<std::uint8_t>(m + p2));
  const U8x16 vm = simd::splat_u8(static_cast<std::uint8_t>(m));
  U8x16 least = simd::splat_u8(255);
  for (int d = 0; d < nd; d += kStep) {
    const U8x16 l = path_block(prev + d, simd::load_u8x16(c + d), vp1, jump, vm);
    simd::store(out + d, l);
    least = simd::min_u8(least, l);
  }
  return simd::horizontal_min_u8(least);
}

using sgm::ForwardPixel;

TRAVERSE_SCALAR_KERNEL void forward_scalar(ForwardPixel& f, int p1, std::uint16_t* sums, int nd) {
  for (int k = 0; k < 4; ++k)
    f.least[k] = path_scalar(f.c, f.prev[k], f.m[k], p1, f.p2[k], f.out[k], nd);
  for (int d = 0; d < nd; ++d) {
    sums[d] = static_cast<std::uint16_t>(f.back[d] + f.out[0][d] + f.out[1][d] + f.out[2][d] +
                                         f.out[3][d]);
  }
}

// All four paths and the sums in one pass over the disparities, so each block of 16 stays in
// registers from its cost to its sum. A path may write over its predecessor (out == prev): the
// next block's shifted predecessor is loaded before this block is stored.
void forward_vector(ForwardPixel& f, int p1, std::uint16_t* sums, int nd) {
  const U8x16 vp1 = simd::splat_u8(static_cast<std::uint8_t>(p1));
  U8x16 jump[4], vm[4], least[4], below[4];
  for (int k = 0; k < 4; ++k) {
    jump[k] = simd::splat_u8(static_cast<std::uint8_t>(f.m[k] + f.p2[k]));
    vm[k] = simd::splat_u8(static_cast<std::uint8_t>(f.m[k]));
    least[k] = simd::splat_u8(255);
    below[k] = simd::load_u8x16(f.prev[k] - 1);
  }
  I16x8 least_sum = simd::splat_i16(0x7FFF);
  for (int d = 0; d < nd; d += kStep) {
    const U8x16 c = simd::load_u8x16(f.c + d);
    const U8x16 back = simd::load_u8x16(f.back + d);
    U16x8 s0 = simd::widen_lo(back);
    U16x8 s1 = simd::widen_hi(back);
    for (int k = 0; k < 4; ++k) {
      const std::uint8_t* prev = f.prev[k] + d;
      const U8x16 same = simd::load_u8x16(prev);
      const U8x16 above = simd::load_u8x16(prev + 1) + vp1;
      const U8x16 next_below = simd::load_u8x16(prev + kStep - 1);  // pads cover the last block
      const U8x16 l =
          c +
          (simd::min_u8(simd::min_u8(same, below[k] + vp1), simd::min_u8(above, jump[k])) - vm[k]);
      simd::store(f.out[k] + d, l);
      below[k] = next_below;
      least[k] = simd::min_u8(least[k], l);
      s0 += simd::widen_lo(l);
      s1 += simd::widen_hi(l);
    }
    simd::store(sums + d, s0);
    simd::store(sums + d + 8, s1);
    least_sum = simd::min_i16(least_sum, simd::min_i16(as_i16(s0), as_i16(s1)));
  }
  for (int k = 0; k < 4; ++k)
    f.least[k] = simd::horizontal_min_u8(least[k]);
  f.least_sum = simd::horizontal_min(least_sum);
}

using sgm::Winner;

// The first disparity of least sum, and whether every disparity other than it and its two
// neighbours costs more than best * unique_scale / 100.
TRAVERSE_SCALAR_KERNEL Winner winner_scalar(const std::uint16_t* __restrict s, int /*least*/,
                                            int unique_scale, int nd) {
  Winner w{0, s[0], false};
  for (int d = 1; d < nd; ++d) {
    if (s[d] < w.cost) {
      w.cost = s[d];
      w.best = d;
    }
  }
  int runner_up = 0xFFFF;
  for (int d = 0; d < nd; ++d) {
    if ((d < w.best - 1 || d > w.best + 1) && s[d] < runner_up)
      runner_up = s[d];
  }
  w.unique = runner_up * 100 > w.cost * unique_scale;
  return w;
}

// The same answer with vector compares: the first lane equal to the least sum (known from the
// forward pass), then whether any sum outside best - 1 .. best + 1 is within the uniqueness limit.
// The sums are below 0x8000, so signed compares order them.
Winner winner_vector(const std::uint16_t* __restrict s, int least, int unique_scale, int nd) {
  Winner w{0, least, false};
  const I16x8 lv = simd::splat_i16(static_cast<std::int16_t>(least));
  for (int d = 0;; d += kStep) {  // the least is in some lane
    const unsigned bits = simd::mask_bits(as_i16(simd::load_u16x8(s + d)) == lv,
                                          as_i16(simd::load_u16x8(s + d + 8)) == lv);
    if (bits != 0) {
      w.best = d + __builtin_ctz(bits);
      break;
    }
  }
  // c * 100 <= best * scale  <=>  c < floor(best * scale / 100) + 1. Counts the sums within the
  // limit (each lane's compare is -1 or 0), then takes out best - 1 .. best + 1.
  const int limit = w.cost * unique_scale / 100 + 1;
  const I16x8 lv_limit = simd::splat_i16(static_cast<std::int16_t>(limit));
  I16x8 count = I16x8{};
  for (int d = 0; d < nd; d += simd::kLanes16)
    count += lv_limit > as_i16(simd::load_u16x8(s + d));
  int close = 0;
  for (int i = 0; i < simd::kLanes16; ++i)
    close -= count[i];
  for (int k = std::max(0, w.best - 1); k <= std::min(nd - 1, w.best + 1); ++k)
    close -= s[k] < limit;
  w.unique = close == 0;
  return w;
}

inline int round_div(int num, int den) {
  return num >= 0 ? (2 * num + den) / (2 * den) : -((-2 * num + den) / (2 * den));
}

}  // namespace

SgmMatcher::SgmMatcher(int width, int height, const MatcherParams& params)
    : width_(width), height_(height), params_(params) {
  why_ = check_matcher_params(params);
  if (why_ != nullptr)
    return;
  if (width <= 0 || height <= 0 || width > 8192 || height > 8192) {
    why_ = "image size must be 1..8192 in each direction";
    return;
  }
  if (width <= params.min_disparity || width < 2 * kCensusRadius + 1 ||
      height < 2 * kCensusRadius + 1) {
    why_ = "image too small for the census window and disparity range";
    return;
  }
  set_avx2(true);
  nd_ = params.num_disparities;
  slot_ = (nd_ + kSlotPad + 31) / 32 * 32;  // 32-byte loads stay inside fewer cache lines
  right_stride_ = width + params.min_disparity + nd_ + kStep;
  // P2 across an intensity step g: P2 * g0 / (g0 + g), at least P1 (Hirschmüller 2008, eq. 12).
  for (int g = 0; g < 256; ++g) {
    const int g0 = params.sgm_p2_gradient;
    const int p2 = g0 == 0 ? params.sgm_p2 : params.sgm_p2 * g0 / (g0 + g);
    p2_table_[g] = static_cast<std::uint8_t>(std::max(params.sgm_p1, p2));
  }

  const auto w = static_cast<std::size_t>(width);
  const auto h = static_cast<std::size_t>(height);
  const auto nd = static_cast<std::size_t>(nd_);
  const auto slot_bytes = static_cast<std::size_t>(slot_);
  const auto slots = (w + 1 + kExtraSlots) * slot_bytes;
  const auto along = (3 + kExtraSlots) * slot_bytes;
  auto rounded = [](std::size_t b) { return (b + 63) / 64 * 64; };
  bytes_ = rounded(3 * w * h) + rounded(3 * h * static_cast<std::size_t>(right_stride_)) +
           rounded(w * nd) + rounded(slots) * 4 + rounded(along) + rounded(w + 1) * 3 +
           rounded(nd * 2) + rounded(w * 2) * 2 + rounded((w + nd + kStep) * 2) * 2 +
           rounded((w + 2) * (h + 2)) * 3 + rounded(w * h * 4) + rounded(5 * w) + 64;
  memory_.reset(new (std::nothrow) std::uint8_t[bytes_]);
  if (!memory_) {
    why_ = "out of memory";
    return;
  }
  std::memset(memory_.get(), 0, bytes_);
  const auto base = reinterpret_cast<std::uintptr_t>(memory_.get());
  std::uint8_t* cursor = memory_.get() + ((64 - base % 64) % 64);
  census_left_ = carve<std::uint8_t>(cursor, 3 * w * h);
  census_right_ = carve<std::uint8_t>(cursor, 3 * h * static_cast<std::size_t>(right_stride_));
  costs_ = carve<std::uint8_t>(cursor, w * nd);
  backward_ = carve<std::uint8_t>(cursor, slots);
  along_ = carve<std::uint8_t>(cursor, along);
  for (auto& ring : rings_)
    ring = carve<std::uint8_t>(cursor, slots);
  for (auto& minima : ring_minima_)
    minima = carve<std::uint8_t>(cursor, w + 1);
  sums_ = carve<std::uint16_t>(cursor, nd);
  left_best_ = carve<std::int16_t>(cursor, w);
  left_value_ = carve<std::int16_t>(cursor, w);
  right_best_cost_ = carve<std::uint16_t>(cursor, w + nd + kStep);
  right_best_d_ = carve<std::uint16_t>(cursor, w + nd + kStep);
  visited_ = carve<std::uint8_t>(cursor, (w + 2) * (h + 2));
  padded_ = carve<std::int16_t>(cursor, (w + 2) * (h + 2));
  std::fill(padded_, padded_ + (w + 2) * (h + 2), kInvalidDisparity);  // the border stays so
  region_ = carve<std::int32_t>(cursor, w * h);
  penalties_ = carve<std::uint8_t>(cursor, 5 * w);
}

SgmMatcher::~SgmMatcher() = default;

// The per-disparity kernels of each kind; the rest of the matcher branches on params_.kernel.
struct SgmMatcher::Kernels {
  void (*costs)(std::uint8_t*, std::uint8_t, std::uint8_t, std::uint8_t, const std::uint8_t*,
                const std::uint8_t*, const std::uint8_t*, int);
  int (*path)(const std::uint8_t*, const std::uint8_t*, int, int, int, std::uint8_t*, int);
  void (*forward)(ForwardPixel&, int, std::uint16_t*, int);
  Winner (*winner)(const std::uint16_t*, int, int, int);
};

namespace {
constexpr SgmMatcher::Kernels kScalarKernels{costs_scalar, path_scalar, forward_scalar,
                                             winner_scalar};
constexpr SgmMatcher::Kernels kVectorKernels{costs_vector, path_vector, forward_vector,
                                             winner_vector};
#if defined(TRAVERSE_SGM_AVX2)
constexpr SgmMatcher::Kernels kAvx2Kernels{sgm::costs_avx2, sgm::path_avx2, sgm::forward_avx2,
                                           sgm::winner_avx2};
#endif
}  // namespace

void SgmMatcher::choose_kernels() {
  kernels_ = params_.kernel == MatcherKernel::kScalar ? &kScalarKernels : &kVectorKernels;
#if defined(TRAVERSE_SGM_AVX2)
  if (params_.kernel == MatcherKernel::kVector && avx2_)
    kernels_ = &kAvx2Kernels;
#endif
}

void SgmMatcher::set_kernel(MatcherKernel kernel) {
  params_.kernel = kernel;
  choose_kernels();
}

bool SgmMatcher::set_avx2(bool on) {
#if defined(TRAVERSE_SGM_AVX2)
  avx2_ = on && sgm::avx2_available();
#else
  (void)on;
  avx2_ = false;
#endif
  choose_kernels();
  return avx2_;
}

// Census bits of a whole image into three planes; the right image's rows are stored reversed so
// that one left pixel's disparities read ascending addresses.
void SgmMatcher::census(const GreyView& image, std::uint8_t* planes, int stride,
                        bool reversed) const {
  const bool vec = params_.kernel == MatcherKernel::kVector;
  const std::ptrdiff_t plane = static_cast<std::ptrdiff_t>(stride) * height_;
  // A reversed row is built in the costs buffer (at least 16 x width bytes, unused until the
  // rows are matched) and copied backwards.
  std::uint8_t* scratch = costs_;
  for (int y = 0; y < height_; ++y) {
    std::uint8_t* p0 = planes + static_cast<std::ptrdiff_t>(y) * stride;
    std::uint8_t* p1 = p0 + plane;
    std::uint8_t* p2 = p1 + plane;
    if (!reversed) {
      census_row(image, y, vec, p0, p1, p2);
      continue;
    }
    census_row(image, y, vec, scratch, scratch + width_, scratch + 2 * width_);
    for (int x = 0; x < width_; ++x) {
      p0[width_ - 1 - x] = scratch[x];
      p1[width_ - 1 - x] = scratch[width_ + x];
      p2[width_ - 1 - x] = scratch[2 * width_ + x];
    }
  }
}

void SgmMatcher::cost_row(int y) {
  const int nd = nd_;
  const int min_d = params_.min_disparity;
  const std::ptrdiff_t lp = static_cast<std::ptrdiff_t>(width_) * height_;
  const std::ptrdiff_t rp = static_cast<std::ptrdiff_t>(right_stride_) * height_;
  const std::uint8_t* l0 = census_left_ + static_cast<std::ptrdiff_t>(y) * width_;
  const std::uint8_t* r0 = census_right_ + static_cast<std::ptrdiff_t>(y) * right_stride_;
  for (int x = 0; x < width_; ++x) {
    const int base = width_ - 1 - x + min_d;
    std::uint8_t* c = costs_ + static_cast<std::ptrdiff_t>(x) * nd;
    kernels_->costs(c, l0[x], l0[x + lp], l0[x + 2 * lp], r0 + base, r0 + rp + base,
                    r0 + 2 * rp + base, nd);
    // Disparities that would leave the right image: the largest cost, as if every bit differed.
    for (int d = std::max(0, x - min_d + 1); d < nd; ++d)
      c[d] = kMaxCost;
  }
}

// P2 of every pixel of row y on each path, from the grey step to its predecessor: 0 (left), 1-3
// (top-left, top, top-right), 4 (right, the backward path). A path's first pixel has no
// predecessor: step 0 (its P2 does not matter, the path starts there).
void SgmMatcher::row_penalties(const GreyView& left, int y) {
  const std::uint8_t* row = left.row(y);
  const std::uint8_t* up = left.row(y > 0 ? y - 1 : 0);
  const int w = width_;
  auto p2 = [&](int a, int b) { return p2_table_[a > b ? a - b : b - a]; };
  std::uint8_t* p[5];
  for (int k = 0; k < 5; ++k)
    p[k] = penalties_ + static_cast<std::ptrdiff_t>(k) * w;
  const std::uint8_t p2_start = p2_table_[0];
  for (int x = 0; x < w; ++x) {
    const int c = row[x];
    const bool has_left = x > 0, has_right = x + 1 < w;
    p[0][x] = has_left ? p2(c, row[x - 1]) : p2_start;
    p[4][x] = has_right ? p2(c, row[x + 1]) : p2_start;
    if (y == 0) {
      p[1][x] = p[2][x] = p[3][x] = p2_start;
      continue;
    }
    p[1][x] = has_left ? p2(c, up[x - 1]) : p2_start;
    p[2][x] = p2(c, up[x]);
    p[3][x] = has_right ? p2(c, up[x + 1]) : p2_start;
  }
}

// The right-to-left path of row y, kept for the forward pass.
void SgmMatcher::backward_row() {
  const int p1 = params_.sgm_p1;
  int m = 0;  // the border slot (x = width) holds zeros: the path starts with L = C
  for (int x = width_ - 1; x >= 0; --x) {
    const int p2 = penalties_[4 * width_ + x];
    const std::uint8_t* c = costs_ + static_cast<std::ptrdiff_t>(x) * nd_;
    std::uint8_t* out = slot(backward_, x);
    const std::uint8_t* prev = slot(backward_, x + 1);
    m = kernels_->path(c, prev, m, p1, p2, out, nd_);
  }
}

void SgmMatcher::forward_row(int y) {
  const int p1 = params_.sgm_p1;
  // Path 0 comes from the left, paths 1-3 from the row above: (x - 1, x, x + 1 at y - 1).
  // The top-left path of pixel 0 and the top-right path of the last pixel start at the border:
  // their slots hold a pixel of two rows up, so they start this row at zero.
  auto start = [&](int k, int x) {
    const int i = ring_index(k, x, y);
    std::memset(slot(rings_[k], i), 0, static_cast<std::size_t>(nd_));
    ring_minima_[k][i] = 0;
  };
  start(0, 0);
  start(2, width_ - 1);
  int index[3] = {ring_index(0, 0, y), ring_index(1, 0, y), ring_index(2, 0, y)};
  int along_least = 0;
  ForwardPixel f{};
  for (int x = 0; x < width_; ++x) {
    f.c = costs_ + static_cast<std::ptrdiff_t>(x) * nd_;
    f.back = slot(backward_, x);
    f.prev[0] = slot(along_, x == 0 ? 0 : 1 + ((x - 1) & 1));
    f.out[0] = slot(along_, 1 + (x & 1));
    f.m[0] = along_least;
    for (int k = 0; k < 3; ++k) {
      std::uint8_t* s = slot(rings_[k], index[k]);
      f.prev[k + 1] = s;
      f.out[k + 1] = s;  // in place: the kernels read each old value before replacing it
      f.m[k + 1] = ring_minima_[k][index[k]];
    }
    for (int k = 0; k < 4; ++k)
      f.p2[k] = penalties_[k * width_ + x];
    kernels_->forward(f, p1, sums_, nd_);
    along_least = f.least[0];
    for (int k = 0; k < 3; ++k) {
      ring_minima_[k][index[k]] = static_cast<std::uint8_t>(f.least[k + 1]);
      if (++index[k] == width_ + 1)
        index[k] = 0;
    }
    select(x, sums_, f.least_sum);
  }
}

// Winner, uniqueness, sub-pixel value and the right image's winners of pixel x.
void SgmMatcher::select(int x, std::uint16_t* s, int least) {
  const int min_d = params_.min_disparity;
  const int searchable = std::min(nd_, x - min_d + 1);
  if (searchable <= 0) {
    left_best_[x] = kOutside;
    return;
  }
  // Near the left edge only `searchable` disparities exist: the rest may not win.
  if (searchable < nd_) {
    least = s[0];
    for (int d = 1; d < searchable; ++d)
      least = std::min<int>(least, s[d]);
    for (int d = searchable; d < nd_; ++d)
      s[d] = kNoCost;
  }
  const int unique_scale = 100 + params_.uniqueness_ratio;
  const Winner w = kernels_->winner(s, least, unique_scale, nd_);
  if (!w.unique) {
    left_best_[x] = kNotUnique;
    return;
  }
  // The right image's winners, as StereoSGBM keeps them: each unique left winner offers itself
  // to the right pixel it matched, the least sum keeps it (the smallest disparity on ties, since
  // x ascends). One update per pixel instead of D.
  if (params_.lr_max_diff >= 0) {
    const int xr = width_ - 1 - (x - min_d - w.best);
    if (w.cost < right_best_cost_[xr]) {
      right_best_cost_[xr] = static_cast<std::uint16_t>(w.cost);
      right_best_d_[xr] = static_cast<std::uint16_t>(w.best);
    }
  }
  left_best_[x] = static_cast<std::int16_t>(w.best);
  int value = (min_d + w.best) * kDisparityScale;
  if (params_.subpixel != SubpixelFit::kNone && w.best > 0 && w.best < searchable - 1) {
    const int cm = s[w.best - 1];
    const int cp = s[w.best + 1];
    const int den = params_.subpixel == SubpixelFit::kEquiangular ? 2 * (std::max(cm, cp) - w.cost)
                                                                  : 2 * (cm + cp - 2 * w.cost);
    if (den > 0)
      value += std::clamp(round_div(kDisparityScale * (cm - cp), den), -kDisparityScale / 2,
                          kDisparityScale / 2);
  }
  left_value_[x] = static_cast<std::int16_t>(value);
}

void SgmMatcher::finish_row(int y, DisparityView out, MatchStats& stats) {
  const int min_d = params_.min_disparity;
  const bool lr = params_.lr_max_diff >= 0;
  std::int16_t* o = out.row(y);
  for (int x = 0; x < width_; ++x) {
    const int best = left_best_[x];
    o[x] = kInvalidDisparity;
    if (best == kOutside)
      continue;
    if (best == kNotUnique) {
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
    o[x] = left_value_[x];
    ++stats.valid;
  }
}

// Removes connected regions (4-neighbours within sgm_speckle_range px) of fewer than
// sgm_speckle_window pixels: small blobs of wrong disparity that a smoothness term leaves behind
// (Hirschmüller 2008, section 3.4; OpenCV's filterSpeckles). Breadth-first, the region itself is
// the queue. Returns the pixels removed.
int SgmMatcher::speckle_filter(DisparityView out) {
  const int window = params_.sgm_speckle_window;
  const int range = params_.sgm_speckle_range * kDisparityScale;
  // On a copy with a border of invalid pixels, so neighbours need no bounds checks.
  const int pw = width_ + 2;
  const auto row_bytes = static_cast<std::size_t>(width_) * sizeof(std::int16_t);
  for (int y = 0; y < height_; ++y)
    std::memcpy(padded_ + (y + 1) * pw + 1, out.row(y), row_bytes);
  std::memset(visited_, 0, static_cast<std::size_t>(pw) * (height_ + 2));
  int removed = 0;
  for (int y = 0; y < height_; ++y) {
    for (int x = 0; x < width_; ++x) {
      const int seed = (y + 1) * pw + x + 1;
      if (visited_[seed] != 0 || padded_[seed] == kInvalidDisparity)
        continue;
      visited_[seed] = 1;
      int head = 0, tail = 0;
      region_[tail++] = seed;
      while (head < tail) {
        const int i = region_[head++];
        const int d = padded_[i];
        for (const int n : {i - 1, i + 1, i - pw, i + pw}) {
          const int dn = padded_[n];
          if (visited_[n] != 0 || dn == kInvalidDisparity || (dn > d ? dn - d : d - dn) > range)
            continue;
          visited_[n] = 1;
          region_[tail++] = n;
        }
      }
      if (tail < window) {
        for (int k = 0; k < tail; ++k)
          padded_[region_[k]] = kInvalidDisparity;
        removed += tail;
      }
    }
  }
  if (removed > 0) {
    for (int y = 0; y < height_; ++y)
      std::memcpy(out.row(y), padded_ + (y + 1) * pw + 1, row_bytes);
  }
  return removed;
}

MatchStatus SgmMatcher::match(const GreyView& left, const GreyView& right, DisparityView out,
                              MatchStats* stats) {
  if (!ready())
    return MatchStatus::kNotReady;
  if (!pair_fits(left, right, out, width_, height_))
    return MatchStatus::kSizeMismatch;
  census(left, census_left_, width_, false);
  census(right, census_right_, right_stride_, true);

  // Every path starts at the image border with L = C: zero predecessors, least 0. The pads either
  // side of each pixel's costs exceed any real cost once P1 is added, and never wrap.
  const auto pad = static_cast<std::uint8_t>(255 - params_.sgm_p1);
  auto reset = [&](std::uint8_t* buffer, int slots) {
    std::memset(buffer, pad, static_cast<std::size_t>(slots + kExtraSlots) * slot_);
    for (int i = 0; i < slots; ++i)
      std::memset(slot(buffer, i), 0, static_cast<std::size_t>(nd_));
  };
  reset(backward_, width_ + 1);
  reset(along_, 3);
  for (int k = 0; k < 3; ++k) {
    reset(rings_[k], width_ + 1);
    std::memset(ring_minima_[k], 0, static_cast<std::size_t>(width_) + 1);
  }

  MatchStats local;
  const bool lr = params_.lr_max_diff >= 0;
  for (int y = 0; y < height_; ++y) {
    if (lr) {
      std::fill(right_best_cost_, right_best_cost_ + width_, kNoCost);
      std::fill(right_best_d_, right_best_d_ + width_, std::uint16_t{0xFFFF});
    }
    cost_row(y);
    row_penalties(left, y);
    backward_row();
    forward_row(y);
    finish_row(y, out, local);
  }
  if (params_.sgm_speckle_window > 0) {
    local.speckles = speckle_filter(out);
    local.valid -= local.speckles;
  }
  if (stats != nullptr)
    *stats = local;
  return MatchStatus::kOk;
}

}  // namespace traverse::perception
