// Internal to perception/stereo (sgm_matcher.cpp and sgm_avx2.cpp): what one pixel's forward
// step of the semi-global matcher needs (Hirschmüller 2008, section 3.2; docs/stereo.md), and the
// AVX2 kernels that x86-64 hosts use when the CPU has AVX2. They compute exactly what the SSE2 /
// NEON kernels in sgm_matcher.cpp compute, 32 disparities per step instead of 16.
#pragma once

#include <cstdint>

namespace traverse::perception::sgm {

// The four forward paths of one pixel and the sum of all five: `back` is the right-to-left path
// at this pixel, prev[k] the predecessor on path k, m[k] its least, p2[k] the path's P2; the
// kernel writes out[k], least[k], sums[d] and least_sum (the least of sums).
struct ForwardPixel {
  const std::uint8_t* c;
  const std::uint8_t* back;
  const std::uint8_t* prev[4];
  int m[4];
  int p2[4];
  std::uint8_t* out[4];
  int least[4];
  int least_sum;
};

// One pixel's winner: the first disparity of least sum, and whether it is unique (every sum but
// best - 1 .. best + 1 above best x unique_scale / 100).
struct Winner {
  int best = 0;
  int cost = 0;
  bool unique = false;
};

// True when this build has the AVX2 kernels and the CPU runs them.
bool avx2_available();

void costs_avx2(std::uint8_t* c, std::uint8_t l0, std::uint8_t l1, std::uint8_t l2,
                const std::uint8_t* r0, const std::uint8_t* r1, const std::uint8_t* r2, int nd);
int path_avx2(const std::uint8_t* c, const std::uint8_t* prev, int m, int p1, int p2,
              std::uint8_t* out, int nd);
void forward_avx2(ForwardPixel& f, int p1, std::uint16_t* sums, int nd);
Winner winner_avx2(const std::uint16_t* sums, int least, int unique_scale, int nd);

}  // namespace traverse::perception::sgm
