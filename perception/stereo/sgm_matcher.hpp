// SP1 stereo correlation at semi-global accuracy (paper section 3.1.1; DESIGN.md sections 1 and
// 3; docs/stereo.md): H. Hirschmüller, "Stereo processing by semiglobal matching and mutual
// information", IEEE TPAMI 30(2), 2008, section 3.2 (cost aggregation along 1D paths, P1/P2 with P2
// adapted to the intensity gradient) and 3.3-3.4 (winner, sub-pixel, left-right check, speckle
// removal), over the census transform of R. Zabih and J. Woodfill, "Non-parametric local
// transforms for computing visual correspondence", ECCV 1994 (5x5 window, 24 bits, Hamming
// costs). Three paths (left to right, right to left, top to bottom; OpenCV's MODE_SGBM_3WAY) or
// five (and the two diagonals from the row above; MODE_SGBM) in one top-down pass (sgm_paths).
// Every buffer is taken at construction for one image size and disparity range, so match()
// allocates nothing, throws nothing and needs no OpenCV (it builds and runs on every board).
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>

#include "perception/stereo/disparity_matcher.hpp"

namespace traverse::perception {

namespace sgm {
struct Winner;
}  // namespace sgm

class SgmMatcher {
 public:
  // Start-up: takes every buffer. ready() is false for bad parameters or sizes; why() says why.
  // Uses min_disparity, num_disparities, uniqueness_ratio, lr_max_diff, subpixel, kernel and the
  // sgm_* fields of `params`.
  SgmMatcher(int width, int height, const MatcherParams& params);
  ~SgmMatcher();
  SgmMatcher(const SgmMatcher&) = delete;
  SgmMatcher& operator=(const SgmMatcher&) = delete;

  bool ready() const { return why_ == nullptr; }
  const char* why() const { return why_; }
  int width() const { return width_; }
  int height() const { return height_; }
  const MatcherParams& params() const { return params_; }
  // Switches between the scalar reference and the vector kernel (results are identical).
  void set_kernel(MatcherKernel kernel);
  // x86-64: the vector kernel takes 32 disparities per step with AVX2 when the CPU has it (the
  // default), 16 with SSE2 otherwise; false forces SSE2 (the tests compare both with the scalar
  // reference). Returns whether AVX2 is now used; always false on other processors.
  bool set_avx2(bool on);
  std::size_t bytes() const { return bytes_; }

  // Left is the reference image. Pixels without a disparity (the leftmost min_disparity columns,
  // rejected matches, removed speckles) get kInvalidDisparity; near the left edge only the
  // disparities that stay inside the right image are searched. Allocation-free.
  MatchStatus match(const GreyView& left, const GreyView& right, DisparityView out,
                    MatchStats* stats = nullptr);

  // The largest census Hamming cost (24 bits in a 5x5 window).
  static constexpr int kMaxCost = 24;
  // The per-disparity loops of one kernel (sgm_matcher.cpp).
  struct Kernels;

 private:
  void census(const GreyView& image, std::uint8_t* planes, int stride, bool reversed) const;
  void cost_row(int y);
  void row_penalties(const GreyView& left, int y);
  void backward_row(int y);
  // Row y's forward paths and winners; with `next`, row y + 1's right-to-left path at the same
  // time (its one long dependency chain then overlaps row y's independent work).
  void forward_row(int y, bool next);
  void select(int x, const sgm::Winner& w);
  void finish_row(int y, DisparityView out, MatchStats& stats);
  int speckle_filter(DisparityView out);
  // Slot i of a path buffer: D costs after kSlotPad pad bytes; the next slot's pad follows.
  std::uint8_t* slot(std::uint8_t* buffer, int i) const {
    return buffer + static_cast<std::ptrdiff_t>(i) * slot_ + kSlotPad;
  }
  // The ring slot of path k (top-left, top, top-right) for pixel (x, y): skewed by -y, 0, +y
  // modulo width + 1, so that a pixel's predecessor on the row above sits in the slot the pixel
  // writes, and one buffer per path serves both rows.
  int ring_index(int k, int x, int y) const {
    const int r = width_ + 1;
    return ((x + (k - 1) * y) % r + r) % r;
  }

  void choose_kernels();

  static constexpr int kSlotPad = 16;    // pad bytes between two pixels' D path costs
  static constexpr int kExtraSlots = 2;  // after a buffer's last slot: room for wide loads
  static constexpr std::int16_t kRejected = -1;
  static constexpr std::int16_t kNotUnique = -2;

  int width_ = 0;
  int height_ = 0;
  MatcherParams params_;
  const char* why_ = nullptr;
  bool avx2_ = false;
  const Kernels* kernels_ = nullptr;
  int nd_ = 0;
  int slot_ = 0;          // bytes per pixel in the path buffers: D + 2 pads
  int right_stride_ = 0;  // bytes per reversed right census row
  std::size_t bytes_ = 0;
  std::uint8_t p2_table_[256] = {};  // P2 by |grey difference| along the path

  std::unique_ptr<std::uint8_t[]> memory_;
  std::uint8_t* census_left_ = nullptr;   // 3 planes of height x width (bits 0-7, 8-15, 16-23)
  std::uint8_t* census_right_ = nullptr;  // 3 planes of height x right_stride_, rows reversed
  // Two rows of each, indexed y & 1: the census costs (width x D), the right-to-left path (width +
  // 1 slots: the path, then a border) and the P2 per path (5 x width, row_penalties).
  std::uint8_t* costs_[2] = {};
  std::uint8_t* backward_[2] = {};
  std::uint8_t* penalties_[2] = {};
  std::uint8_t* along_ = nullptr;       // 3 slots: a zero border and two alternating for the
                                        // path from the left
  std::uint8_t* rings_[3] = {};         // width + 1 slots each (ring_index)
  std::uint8_t* ring_minima_[3] = {};   // width + 1: each ring slot's least path cost
  std::uint16_t* sums_ = nullptr;       // D: one pixel's aggregated cost
  std::int16_t* left_best_ = nullptr;   // width: the row's winners, or kRejected/kNotUnique
  std::int16_t* left_value_ = nullptr;  // width: their sub-pixel disparities
  // The right image's winners among the left winners, indexed width - 1 - xr.
  std::uint16_t* right_best_cost_ = nullptr;
  std::uint16_t* right_best_d_ = nullptr;
  // The speckle filter's: the output copied with a border of invalid pixels (so neighbours need
  // no bounds checks; it also marks the pixels reached), (width + 2) x (height + 2), and the region
  // being grown (indices into the copy), width x height.
  std::int16_t* padded_ = nullptr;
  std::int32_t* region_ = nullptr;
};

}  // namespace traverse::perception
