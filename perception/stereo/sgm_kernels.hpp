// Internal to perception/stereo (sgm_matcher.cpp and sgm_avx2.cpp): what one pixel's forward
// step of the semi-global matcher needs (Hirschmüller 2008, section 3.2; docs/stereo.md), and the
// AVX2 kernels that x86-64 hosts use when the CPU has AVX2. They compute exactly what the SSE2 /
// NEON kernels in sgm_matcher.cpp compute, 32 disparities per step instead of 16.
#pragma once

#include <cstddef>
#include <cstdint>

namespace traverse::perception::sgm {

// One pixel's winner: the first disparity of least sum among the first `searchable`, and whether
// it is unique (every sum but best - 1 .. best + 1 above best x unique_scale / 100).
struct Winner {
  int best = 0;
  int cost = 0;
  bool unique = false;
  int below = 0;  // the sums at best - 1 and best + 1 (0 outside 0..D - 1), for the sub-pixel fit
  int above = 0;
};

// Larger than any sum of five paths (5 x 139): what a disparity that may not win costs.
constexpr std::uint16_t kNoCost = 0x7FFF;

// The forward paths of one pixel (`paths`: 2 or 4; 0 from the left, 1 from the top, 2 and 3 from
// the top-left and top-right), the sum of them and the right-to-left path, and its winner: `back`
// is the right-to-left path at this pixel, prev[k] the predecessor on path k, m[k] its least,
// p2[k] the path's P2; only the first `searchable` (>= 1) disparities stay inside the right image.
// The kernel writes out[k], least[k], winner and the sums (scratch, in an order of its own).
struct ForwardPixel {
  const std::uint8_t* c;
  const std::uint8_t* back;
  const std::uint8_t* prev[4];
  int m[4];
  int p2[4];
  int paths;
  bool pairs_fit_bytes;  // P2 <= 103: two path costs (<= 24 + P2) add up exactly in a byte
  int searchable;
  int unique_scale;  // 100 + uniqueness ratio
  std::uint8_t* out[4];
  int least[4];
  Winner winner;
  // With next_c set, one step of another row's right-to-left path as well (costs, predecessor,
  // its least, P2, output, the new least): its one long dependency chain then overlaps this
  // pixel's independent work.
  const std::uint8_t* next_c;
  const std::uint8_t* next_prev;
  int next_m;
  int next_p2;
  std::uint8_t* next_out;
  int next_least;
};

// True when this build has the AVX2 kernels and the CPU runs them.
bool avx2_available();

// Census bits (5x5, sgm_matcher.cpp's census_pixel) of the pixels x0 + 32 k < x1 - 31 of one row,
// as three byte planes; rows[0..4] are image rows y - 2 .. y + 2 and x0 >= 2, x1 <= width - 2.
// Returns where it stopped (the caller does the rest).
int census_row_avx2(const std::uint8_t* const rows[5], int x0, int x1, std::uint8_t* p0,
                    std::uint8_t* p1, std::uint8_t* p2);

// The census costs of one row, D per pixel: `left` holds the row's three census planes `lp` apart,
// `right` the right image's row (reversed, planes `rp` apart) from min_disparity on, so that pixel
// x's disparity d is at right[width - 1 - x + d].
void costs_row_avx2(std::uint8_t* costs, const std::uint8_t* left, std::ptrdiff_t lp,
                    const std::uint8_t* right, std::ptrdiff_t rp, int width, int nd);
int path_avx2(const std::uint8_t* c, const std::uint8_t* prev, int m, int p1, int p2,
              std::uint8_t* out, int nd);
void forward_avx2(ForwardPixel& f, int p1, std::uint16_t* sums, int nd);
}  // namespace traverse::perception::sgm
