// SP1 stereo correlation (paper section 3.1.1; DESIGN.md sections 1 and 3): an SRI-style block
// matcher on rectified grey images. x-Sobel prefilter, SAD correlation with running sums, texture
// and uniqueness filters, left-right check, sub-pixel fit (equiangular or parabola), int16
// disparities scaled by 16. Every buffer is taken at construction for one image size and disparity
// range, so match() allocates nothing, throws nothing and needs no OpenCV (it builds and runs on
// every board).
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>

namespace traverse::perception {

// Disparities are fixed point, like OpenCV's StereoBM output: value / 16 pixels.
constexpr int kDisparityScale = 16;
constexpr std::int16_t kInvalidDisparity = std::numeric_limits<std::int16_t>::min();

// A grey image the matcher reads; the caller owns the bytes.
struct GreyView {
  const std::uint8_t* data = nullptr;
  int width = 0;
  int height = 0;
  int stride = 0;  // bytes per row

  const std::uint8_t* row(int y) const { return data + static_cast<std::ptrdiff_t>(y) * stride; }
};

// The disparity image the matcher writes; the caller owns the memory.
struct DisparityView {
  std::int16_t* data = nullptr;
  int width = 0;
  int height = 0;
  int stride = 0;  // elements (int16) per row

  std::int16_t* row(int y) const { return data + static_cast<std::ptrdiff_t>(y) * stride; }
};

// Whether a pair and the disparity image are the size a matcher was set up for (both matchers'
// first check: a mismatch is MatchStatus::kSizeMismatch).
inline bool pair_fits(const GreyView& left, const GreyView& right, const DisparityView& out,
                      int width, int height) {
  const auto fits = [&](const GreyView& g) {
    return g.data != nullptr && g.width == width && g.height == height && g.stride >= width;
  };
  return fits(left) && fits(right) && out.data != nullptr && out.width == width &&
         out.height == height && out.stride >= width;
}

// Which matcher SP1 runs (stereo.toml `[matcher] method`).
enum class MatcherMethod : std::uint8_t {
  kBlock,       // DisparityMatcher: SAD block matching (below)
  kSemiGlobal,  // SgmMatcher: census costs aggregated along 3 or 5 paths (sgm_matcher.hpp)
};

enum class MatcherKernel : std::uint8_t {
  kScalar,  // plain loops: the reference the vectorised kernel is tested against
  kVector,  // one fused pass per row, 16 disparities per step (vector types: SSE2, NEON)
};

// Sub-pixel refinement from the best cost and its two neighbours.
enum class SubpixelFit : std::uint8_t {
  kNone,         // whole pixels
  kParabola,     // vertex of the parabola through the three costs
  kEquiangular,  // vertex of the symmetric V through them (StereoBM's fit; suits SAD best)
};

struct MatcherParams {
  MatcherMethod method = MatcherMethod::kBlock;
  int min_disparity = 0;     // >= 0
  int num_disparities = 64;  // multiple of 16 (as StereoBM; the vector kernel takes 8 at a time)
  int window_size = 9;       // odd, 5..21
  int prefilter_cap = 31;    // x-Sobel response clipped to +-cap, 1..63
  // Sum over the window of |prefiltered - cap| (StereoBM's meaning); below it, no match.
  int texture_threshold = 10;
  // Percent: any disparity other than the best and its two neighbours must cost more than
  // best * (100 + ratio) / 100, or the match is ambiguous.
  int uniqueness_ratio = 15;
  // Largest |left disparity - right disparity| in whole pixels; -1 switches the check off.
  int lr_max_diff = 1;
  SubpixelFit subpixel = SubpixelFit::kEquiangular;
  MatcherKernel kernel = MatcherKernel::kVector;
  // Semi-global matching only (method kSemiGlobal; the block matcher ignores them). Penalties on
  // the census cost scale (0..24): P1 for a disparity change of one pixel between neighbours, P2
  // for a larger jump. P2 shrinks across intensity edges, P2 * g0 / (g0 + |grey difference|),
  // never below P1 (sgm_p2_gradient = g0; 0 keeps P2 constant). 24 + 2 * P2 <= 255 keeps the
  // 8-bit path costs exact.
  int sgm_p1 = 8;
  int sgm_p2 = 100;
  int sgm_p2_gradient = 16;
  // Connected regions (4-neighbours differing by at most sgm_speckle_range px) smaller than
  // sgm_speckle_window pixels are removed; 0 switches the filter off.
  int sgm_speckle_window = 100;
  int sgm_speckle_range = 1;
  // Paths aggregated in the one top-down pass: 3 (left to right, right to left, top to bottom, as
  // OpenCV's MODE_SGBM_3WAY) or 5 (and the two diagonals from the row above, as MODE_SGBM).
  int sgm_paths = 3;
};

// Why parameters cannot be used; nullptr when they can. Checked again by the matcher.
const char* check_matcher_params(const MatcherParams& params);

enum class MatchStatus : std::uint8_t { kOk, kNotReady, kSizeMismatch };
const char* to_string(MatchStatus status);

struct MatchStats {
  int valid = 0;            // pixels with a disparity
  int low_texture = 0;      // rejected by the texture filter
  int not_unique = 0;       // rejected by the uniqueness filter
  int lr_inconsistent = 0;  // rejected by the left-right check
  int speckles = 0;         // removed by the speckle filter (semi-global matcher only)
};

class DisparityMatcher {
 public:
  // Start-up: takes every buffer. ready() is false for bad parameters or sizes; why() says why.
  DisparityMatcher(int width, int height, const MatcherParams& params);
  ~DisparityMatcher();
  DisparityMatcher(const DisparityMatcher&) = delete;
  DisparityMatcher& operator=(const DisparityMatcher&) = delete;

  bool ready() const { return why_ == nullptr; }
  const char* why() const { return why_; }
  int width() const { return width_; }
  int height() const { return height_; }
  const MatcherParams& params() const { return params_; }
  // Switches between the scalar and the vector kernel (results are identical).
  void set_kernel(MatcherKernel kernel) { params_.kernel = kernel; }
  // Bytes taken at construction.
  std::size_t bytes() const { return bytes_; }

  // Left is the reference image. Pixels without a disparity (borders, the leftmost
  // min_disparity + num_disparities - 1 + window/2 columns, rejected matches) get
  // kInvalidDisparity. Allocation-free.
  MatchStatus match(const GreyView& left, const GreyView& right, DisparityView out,
                    MatchStats* stats = nullptr);

 private:
  void prefilter(const GreyView& image, std::uint8_t* out, int out_stride, bool reversed) const;
  void texture_row(int y, bool first);
  void cost_row(int y, bool first);
  void select_row(int y, DisparityView out, MatchStats& stats);
  void first_sums_vector(int y);
  template <bool kUpdate, bool kRight>
  void vector_row(int y, DisparityView out, MatchStats& stats);
  int refine(int best, int best_cost, int cm, int cp) const;
  void finish_row(int y, DisparityView out, MatchStats& stats);
  // The left-right check both kernels share: the right image's winner for the pixel that left
  // pixel x matched at disparity `best` must agree within lr_max_diff.
  bool lr_consistent(int x, int min_d, int best) const {
    const int rd = right_best_d_[width_ - 1 - (x - min_d - best)];
    return rd != 0xFFFF && (rd > best ? rd - best : best - rd) <= params_.lr_max_diff;
  }

  // left_best_ codes for rejected pixels.
  static constexpr std::int16_t kLowTexture = -1;
  static constexpr std::int16_t kNotUnique = -2;

  int width_ = 0;
  int height_ = 0;
  MatcherParams params_;
  const char* why_ = nullptr;
  int radius_ = 0;
  int x_lo_ = 0;  // first column with the full disparity range
  int x_hi_ = 0;  // one past the last column with a full window
  int right_stride_ = 0;
  std::size_t bytes_ = 0;

  std::unique_ptr<std::uint8_t[]> memory_;
  std::uint8_t* left_pre_ = nullptr;         // height x width
  std::uint8_t* right_pre_ = nullptr;        // height x right_stride_, each row reversed and padded
  std::uint16_t* column_sums_ = nullptr;     // width x D: SAD down the window's rows per column
  std::uint16_t* costs_ = nullptr;           // width x D: the window SAD of the row (scalar)
  std::int16_t* row_cost_ = nullptr;         // D: one pixel's window SAD, biased (vector)
  std::uint16_t* zero_column_ = nullptr;     // D zeros: the column that leaves the first window
  std::uint8_t* prefilter_row_ = nullptr;    // width: a right row before it is reversed
  std::int16_t* left_best_ = nullptr;        // width: the row's winners (vector), or a code
  std::int16_t* left_value_ = nullptr;       // width: their sub-pixel disparities
  std::int32_t* texture_columns_ = nullptr;  // width
  std::int32_t* texture_ = nullptr;          // width: window texture of the current row
  // The right image's winners, indexed width - 1 - xr so that one left pixel's disparities
  // touch ascending addresses (the vector kernel updates 16 at a time; its costs are biased).
  std::uint16_t* right_best_cost_ = nullptr;  // width (+ padding)
  std::uint16_t* right_best_d_ = nullptr;     // width (+ padding); 0xFFFF: none
};

}  // namespace traverse::perception
