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
constexpr int kCensusRadius = 2;       // 5x5 window, 24 neighbours
constexpr std::int16_t kOutside = -3;  // left_best_: no disparity can be searched here
using sgm::kNoCost;                    // larger than any aggregated cost (5 x 139)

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

// One row of census bits as three byte planes; the vector body takes 16 pixels per step, 32 with
// AVX2.
void census_row(const GreyView& image, int y, bool vector, bool avx2, std::uint8_t* p0,
                std::uint8_t* p1, std::uint8_t* p2) {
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
#if defined(TRAVERSE_SGM_AVX2)
    if (avx2)
      x = sgm::census_row_avx2(rows, x, w - kCensusRadius, p0, p1, p2);
#else
    (void)avx2;
#endif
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

// dst[n - 1 - i] = src[i]: a census row into the right image's reversed rows.
void reverse_bytes(std::uint8_t* __restrict dst, const std::uint8_t* __restrict src, int n,
                   bool vector) {
  int i = 0;
  if (vector) {
    for (; i + kStep <= n; i += kStep) {
      const U8x16 v = simd::load_u8x16(src + i);
#if defined(__clang__)
      const U8x16 r =
          __builtin_shufflevector(v, v, 15, 14, 13, 12, 11, 10, 9, 8, 7, 6, 5, 4, 3, 2, 1, 0);
#else
      const U8x16 r =
          __builtin_shuffle(v, U8x16{15, 14, 13, 12, 11, 10, 9, 8, 7, 6, 5, 4, 3, 2, 1, 0});
#endif
      simd::store(dst + n - kStep - i, r);
    }
  }
  for (; i < n; ++i)
    dst[n - 1 - i] = src[i];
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

// The census costs of one row (sgm_kernels.hpp, costs_row_avx2), with a per-pixel kernel.
template <void (*kPixel)(std::uint8_t*, std::uint8_t, std::uint8_t, std::uint8_t,
                         const std::uint8_t*, const std::uint8_t*, const std::uint8_t*, int)>
void costs_row(std::uint8_t* costs, const std::uint8_t* left, std::ptrdiff_t lp,
               const std::uint8_t* right, std::ptrdiff_t rp, int width, int nd) {
  for (int x = 0; x < width; ++x) {
    const std::uint8_t* r = right + (width - 1 - x);
    kPixel(costs + static_cast<std::ptrdiff_t>(x) * nd, left[x], left[x + lp], left[x + 2 * lp], r,
           r + rp, r + 2 * rp, nd);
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

using sgm::Winner;

// Near the left edge only `searchable` disparities stay inside the right image: the rest may not
// win (kNoCost). Returns the least of the sums that remain.
int mask_unsearchable(std::uint16_t* s, int least, int searchable, int nd) {
  if (searchable == nd)
    return least;
  least = s[0];
  for (int d = 1; d < searchable; ++d)
    least = std::min<int>(least, s[d]);
  for (int d = searchable; d < nd; ++d)
    s[d] = kNoCost;
  return least;
}

// The first disparity of least sum, and whether every disparity other than it and its two
// neighbours costs more than best * unique_scale / 100.
TRAVERSE_SCALAR_KERNEL Winner winner_scalar(std::uint16_t* __restrict s, int least, int searchable,
                                            int unique_scale, int nd) {
  mask_unsearchable(s, least, searchable, nd);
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
Winner winner_vector(std::uint16_t* __restrict s, int least, int searchable, int unique_scale,
                     int nd) {
  least = mask_unsearchable(s, least, searchable, nd);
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

using sgm::ForwardPixel;

// The sums either side of the winner, for the sub-pixel fit.
Winner with_neighbours(Winner w, const std::uint16_t* sums, int nd) {
  w.below = w.best > 0 ? sums[w.best - 1] : 0;
  w.above = w.best + 1 < nd ? sums[w.best + 1] : 0;
  return w;
}

TRAVERSE_SCALAR_KERNEL void forward_scalar(ForwardPixel& f, int p1, std::uint16_t* sums, int nd) {
  for (int k = 0; k < f.paths; ++k)
    f.least[k] = path_scalar(f.c, f.prev[k], f.m[k], p1, f.p2[k], f.out[k], nd);
  for (int d = 0; d < nd; ++d) {
    int sum = f.back[d];
    for (int k = 0; k < f.paths; ++k)
      sum += f.out[k][d];
    sums[d] = static_cast<std::uint16_t>(sum);
  }
  f.winner = with_neighbours(winner_scalar(sums, 0, f.searchable, f.unique_scale, nd), sums, nd);
  if (f.next_c != nullptr)
    f.next_least = path_scalar(f.next_c, f.next_prev, f.next_m, p1, f.next_p2, f.next_out, nd);
}

// The kPaths forward paths and the sums in one pass over the disparities, then the winner, so each
// block of 16 stays in registers from its cost to its sum. A path may write over its predecessor
// (out == prev): the next block's shifted predecessor is loaded before this block is stored.
template <int kPaths>
void forward_paths_vector(ForwardPixel& f, int p1, std::uint16_t* sums, int nd) {
  const U8x16 vp1 = simd::splat_u8(static_cast<std::uint8_t>(p1));
  U8x16 jump[kPaths], vm[kPaths], least[kPaths], below[kPaths];
  for (int k = 0; k < kPaths; ++k) {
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
    for (int k = 0; k < kPaths; ++k) {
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
  for (int k = 0; k < kPaths; ++k)
    f.least[k] = simd::horizontal_min_u8(least[k]);
  f.winner = with_neighbours(
      winner_vector(sums, simd::horizontal_min(least_sum), f.searchable, f.unique_scale, nd), sums,
      nd);
}

void forward_vector(ForwardPixel& f, int p1, std::uint16_t* sums, int nd) {
  if (f.paths == 2)
    forward_paths_vector<2>(f, p1, sums, nd);
  else
    forward_paths_vector<4>(f, p1, sums, nd);
  if (f.next_c != nullptr)
    f.next_least = path_vector(f.next_c, f.next_prev, f.next_m, p1, f.next_p2, f.next_out, nd);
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
           (rounded(w * nd) + rounded(slots) + rounded(5 * w)) * 2 + rounded(slots) * 3 +
           rounded(along) + rounded(w + 1) * 3 + rounded(nd * 2) + rounded(w * 2) * 2 +
           rounded((w + nd + kStep) * 2) * 2 + rounded((w + 2) * (h + 2)) * 2 + rounded(w * h * 4) +
           64;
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
  for (int i = 0; i < 2; ++i) {
    costs_[i] = carve<std::uint8_t>(cursor, w * nd);
    backward_[i] = carve<std::uint8_t>(cursor, slots);
    penalties_[i] = carve<std::uint8_t>(cursor, 5 * w);
  }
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
  padded_ = carve<std::int16_t>(cursor, (w + 2) * (h + 2));
  std::fill(padded_, padded_ + (w + 2) * (h + 2), kInvalidDisparity);  // the border stays so
  region_ = carve<std::int32_t>(cursor, w * h);
}

SgmMatcher::~SgmMatcher() = default;

// The per-disparity kernels of each kind; the rest of the matcher branches on params_.kernel.
struct SgmMatcher::Kernels {
  void (*costs_row)(std::uint8_t*, const std::uint8_t*, std::ptrdiff_t, const std::uint8_t*,
                    std::ptrdiff_t, int, int);
  int (*path)(const std::uint8_t*, const std::uint8_t*, int, int, int, std::uint8_t*, int);
  void (*forward)(ForwardPixel&, int, std::uint16_t*, int);
};

namespace {
constexpr SgmMatcher::Kernels kScalarKernels{costs_row<costs_scalar>, path_scalar, forward_scalar};
constexpr SgmMatcher::Kernels kVectorKernels{costs_row<costs_vector>, path_vector, forward_vector};
#if defined(TRAVERSE_SGM_AVX2)
constexpr SgmMatcher::Kernels kAvx2Kernels{sgm::costs_row_avx2, sgm::path_avx2, sgm::forward_avx2};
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
  std::uint8_t* scratch = costs_[0];
  for (int y = 0; y < height_; ++y) {
    std::uint8_t* p0 = planes + static_cast<std::ptrdiff_t>(y) * stride;
    std::uint8_t* p1 = p0 + plane;
    std::uint8_t* p2 = p1 + plane;
    if (!reversed) {
      census_row(image, y, vec, vec && avx2_, p0, p1, p2);
      continue;
    }
    census_row(image, y, vec, vec && avx2_, scratch, scratch + width_, scratch + 2 * width_);
    reverse_bytes(p0, scratch, width_, vec);
    reverse_bytes(p1, scratch + width_, width_, vec);
    reverse_bytes(p2, scratch + 2 * width_, width_, vec);
  }
}

void SgmMatcher::cost_row(int y) {
  const int nd = nd_;
  const int min_d = params_.min_disparity;
  const std::ptrdiff_t lp = static_cast<std::ptrdiff_t>(width_) * height_;
  const std::ptrdiff_t rp = static_cast<std::ptrdiff_t>(right_stride_) * height_;
  const std::uint8_t* l0 = census_left_ + static_cast<std::ptrdiff_t>(y) * width_;
  const std::uint8_t* r0 = census_right_ + static_cast<std::ptrdiff_t>(y) * right_stride_;
  kernels_->costs_row(costs_[y & 1], l0, lp, r0 + min_d, rp, width_, nd);
  // Disparities that would leave the right image: the largest cost, as if every bit differed.
  for (int x = 0; x < std::min(width_, min_d + nd - 1); ++x) {
    const int searchable = std::max(0, x - min_d + 1);
    std::memset(costs_[y & 1] + static_cast<std::ptrdiff_t>(x) * nd + searchable, kMaxCost,
                static_cast<std::size_t>(nd - searchable));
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
    p[k] = penalties_[y & 1] + static_cast<std::ptrdiff_t>(k) * w;
  const std::uint8_t p2_start = p2_table_[0];
  const bool diagonals = params_.sgm_paths == 5;
  for (int x = 0; x < w; ++x) {
    const int c = row[x];
    const bool has_left = x > 0, has_right = x + 1 < w;
    p[0][x] = has_left ? p2(c, row[x - 1]) : p2_start;
    p[4][x] = has_right ? p2(c, row[x + 1]) : p2_start;
    if (y == 0) {
      p[1][x] = p[2][x] = p[3][x] = p2_start;
      continue;
    }
    p[1][x] = p2(c, up[x]);
    if (diagonals) {
      p[2][x] = has_left ? p2(c, up[x - 1]) : p2_start;
      p[3][x] = has_right ? p2(c, up[x + 1]) : p2_start;
    }
  }
}

// The right-to-left path of row y, kept for the forward pass (row 0's; forward_row makes the
// others).
void SgmMatcher::backward_row(int y) {
  const int p1 = params_.sgm_p1;
  const std::uint8_t* penalties = penalties_[y & 1] + 4 * width_;
  const std::uint8_t* costs = costs_[y & 1];
  std::uint8_t* backward = backward_[y & 1];
  int m = 0;  // the border slot (x = width) holds zeros: the path starts with L = C
  for (int x = width_ - 1; x >= 0; --x) {
    m = kernels_->path(costs + static_cast<std::ptrdiff_t>(x) * nd_, slot(backward, x + 1), m, p1,
                       penalties[x], slot(backward, x), nd_);
  }
}

void SgmMatcher::forward_row(int y, bool next) {
  const int p1 = params_.sgm_p1;
  // Path 0 comes from the left, paths 1-3 from the row above: x, x - 1 and x + 1 at y - 1 (rings
  // 1, 0, 2); three paths use ring 1 only. The top-left path of pixel 0 and the top-right path of
  // the last pixel start at the border: their slots hold a pixel of two rows up, so they start
  // this row at zero.
  const bool diagonals = params_.sgm_paths == 5;
  const int first_ring = diagonals ? 0 : 1;
  const int last_ring = diagonals ? 2 : 1;
  constexpr int kPathOfRing[3] = {2, 1, 3};
  auto start = [&](int k, int x) {
    const int i = ring_index(k, x, y);
    std::memset(slot(rings_[k], i), 0, static_cast<std::size_t>(nd_));
    ring_minima_[k][i] = 0;
  };
  if (diagonals) {
    start(0, 0);
    start(2, width_ - 1);
  }
  int index[3] = {ring_index(0, 0, y), ring_index(1, 0, y), ring_index(2, 0, y)};
  int along_least = 0;
  const std::uint8_t* costs = costs_[y & 1];
  std::uint8_t* backward = backward_[y & 1];
  const std::uint8_t* penalties = penalties_[y & 1];
  // Row y + 1's right-to-left path, from its border slot (zeros) leftwards.
  const std::uint8_t* next_costs = costs_[(y + 1) & 1];
  std::uint8_t* next_backward = backward_[(y + 1) & 1];
  const std::uint8_t* next_penalties = penalties_[(y + 1) & 1] + 4 * width_;
  int next_least = 0;
  ForwardPixel f{};
  f.paths = params_.sgm_paths - 1;
  f.pairs_fit_bytes = params_.sgm_p2 <= 103;
  f.unique_scale = 100 + params_.uniqueness_ratio;
  for (int x = 0; x < width_; ++x) {
    // Near the left edge only the disparities that stay inside the right image may win.
    f.searchable = std::clamp(x - params_.min_disparity + 1, 1, nd_);
    f.c = costs + static_cast<std::ptrdiff_t>(x) * nd_;
    f.back = slot(backward, x);
    f.prev[0] = slot(along_, x == 0 ? 0 : 1 + ((x - 1) & 1));
    f.out[0] = slot(along_, 1 + (x & 1));
    f.m[0] = along_least;
    for (int k = first_ring; k <= last_ring; ++k) {
      std::uint8_t* s = slot(rings_[k], index[k]);
      f.prev[kPathOfRing[k]] = s;
      f.out[kPathOfRing[k]] = s;  // in place: the kernels read each old value before replacing it
      f.m[kPathOfRing[k]] = ring_minima_[k][index[k]];
    }
    for (int k = 0; k < f.paths; ++k)
      f.p2[k] = penalties[k * width_ + x];
    if (next) {
      const int xb = width_ - 1 - x;
      f.next_c = next_costs + static_cast<std::ptrdiff_t>(xb) * nd_;
      f.next_prev = slot(next_backward, xb + 1);
      f.next_m = next_least;
      f.next_p2 = next_penalties[xb];
      f.next_out = slot(next_backward, xb);
    }
    kernels_->forward(f, p1, sums_, nd_);
    next_least = f.next_least;
    along_least = f.least[0];
    for (int k = first_ring; k <= last_ring; ++k) {
      ring_minima_[k][index[k]] = static_cast<std::uint8_t>(f.least[kPathOfRing[k]]);
      if (++index[k] == width_ + 1)
        index[k] = 0;
    }
    select(x, f.winner);
  }
}

// The winner's sub-pixel value and its offer to the right image's winners, pixel x. Whether a pixel
// is unique and whether it beats the right pixel's offer so far change from pixel to pixel with no
// pattern, so they select values instead of branching (a mispredicted branch per pixel cost more
// than the winner search itself).
void SgmMatcher::select(int x, const sgm::Winner& w) {
  const int min_d = params_.min_disparity;
  const int searchable = std::min(nd_, x - min_d + 1);
  if (searchable <= 0) {
    left_best_[x] = kOutside;
    return;
  }
  // The right image's winners, as StereoSGBM keeps them: each unique left winner offers itself
  // to the right pixel it matched, the least sum keeps it (the smallest disparity on ties, since
  // x ascends). One update per pixel instead of D.
  if (params_.lr_max_diff >= 0) {
    const int xr = width_ - 1 - (x - min_d - w.best);
    const std::uint16_t kept_cost = right_best_cost_[xr];
    const std::uint16_t kept_d = right_best_d_[xr];
    const bool offer = w.unique && w.cost < kept_cost;
    right_best_cost_[xr] = offer ? static_cast<std::uint16_t>(w.cost) : kept_cost;
    right_best_d_[xr] = offer ? static_cast<std::uint16_t>(w.best) : kept_d;
  }
  left_best_[x] = w.unique ? static_cast<std::int16_t>(w.best) : kNotUnique;
  int value = (min_d + w.best) * kDisparityScale;
  if (params_.subpixel != SubpixelFit::kNone && w.best > 0 && w.best < searchable - 1) {
    const int cm = w.below;
    const int cp = w.above;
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
  // On a copy with a border of invalid pixels, so neighbours need no bounds checks. Disparities
  // are >= 0; a pixel reached is marked by storing -1 - d (negative like kInvalidDisparity, which
  // no disparity reaches, and d stays readable), so no separate array of marks is cleared.
  const int pw = width_ + 2;
  const auto row_bytes = static_cast<std::size_t>(width_) * sizeof(std::int16_t);
  for (int y = 0; y < height_; ++y)
    std::memcpy(padded_ + (y + 1) * pw + 1, out.row(y), row_bytes);
  auto reached = [](int d) { return static_cast<std::int16_t>(-1 - d); };
  int removed = 0;
  for (int y = 0; y < height_; ++y) {
    for (int x = 0; x < width_; ++x) {
      const int seed = (y + 1) * pw + x + 1;
      if (padded_[seed] < 0)  // invalid or already in a region
        continue;
      padded_[seed] = reached(padded_[seed]);
      int head = 0, tail = 0;
      region_[tail++] = seed;
      while (head < tail) {
        const int i = region_[head++];
        const int d = -1 - padded_[i];
        for (const int n : {i - 1, i + 1, i - pw, i + pw}) {
          const int dn = padded_[n];
          if (dn < 0 || (dn > d ? dn - d : d - dn) > range)
            continue;
          padded_[n] = reached(dn);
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
    // Every pixel is now invalid or reached.
    for (int y = 0; y < height_; ++y) {
      const std::int16_t* p = padded_ + (y + 1) * pw + 1;
      std::int16_t* o = out.row(y);
      for (int x = 0; x < width_; ++x)
        o[x] = p[x] == kInvalidDisparity ? kInvalidDisparity : static_cast<std::int16_t>(-1 - p[x]);
    }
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
  reset(backward_[0], width_ + 1);
  reset(backward_[1], width_ + 1);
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
    if (y == 0) {
      cost_row(0);
      row_penalties(left, 0);
      backward_row(0);
    }
    const bool next = y + 1 < height_;
    if (next) {
      cost_row(y + 1);
      row_penalties(left, y + 1);
    }
    forward_row(y, next);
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
