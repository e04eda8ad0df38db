// The vehicle-centred scrolling map grid of WM1 and WM2 (paper section 4: "No copying, only
// updating, of data is done ... only the borders of the map contain new regions that must be
// initialized"; DESIGN.md section 6). See docs/world-model.md.
//
// Ring indexing: world cell (col, row) always lives at storage (row mod kSize, col mod kSize), so a
// scroll only moves the origin and clears the strips that enter the map. The origin is derived from
// the absolute vehicle position (floor(x / cell)), never from summed deltas, so sub-cell motion is
// carried and the map cannot drift. Orientation as in grid_view.hpp: x east, y north, row 0 south.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <span>
#include <type_traits>

#include "mapping/cost/cost.hpp"
#include "mapping/grid/grid_view.hpp"

namespace traverse::mapping {

// Offered every cell that enters the map after it was reset to Cell{}, so WM2 can fill it from the
// remembered map. Called on the cycle path: must not allocate or throw.
template <class Cell>
struct StripFiller {
  virtual void fill(int world_col, int world_row, Cell& cell) = 0;

 protected:
  ~StripFiller() = default;
};

// World cells [col0, col1) x [row0, row1).
struct CellRect {
  int col0 = 0;
  int row0 = 0;
  int col1 = 0;
  int row1 = 0;

  bool empty() const { return col1 <= col0 || row1 <= row0; }
  int cells() const { return empty() ? 0 : (col1 - col0) * (row1 - row0); }
};

// A piece of a rectangle with no wrap inside: `rows` runs of `cols` contiguous cells, `stride`
// apart in memory. (world_col, world_row) is the world index of `first`.
template <class Cell>
struct GridBlock {
  Cell* first = nullptr;
  int cols = 0;
  int rows = 0;
  int stride = 0;
  int world_col = 0;
  int world_row = 0;

  Cell* row(int r) const { return first + static_cast<std::ptrdiff_t>(r) * stride; }
};

template <class Cell, int kSize>
class ScrollingGrid {
  static_assert(kSize > 0 && kSize <= 4096, "grid side out of range");

 public:
  static constexpr int kSide = kSize;
  static constexpr int kCells = kSize * kSize;
  // World cell indices are kept within +-2^30 so origin + kSize and differences never overflow.
  static constexpr double kMaxCellIndex = 1073741824.0;

  // Start-up: allocates the cells once and centres the map on (x, y). A non-finite or far-off
  // (x, y) centres on 0, 0.
  explicit ScrollingGrid(double cell_size_m, double x = 0.0, double y = 0.0)
      : cell_size_(cell_size_m > 0.0 ? cell_size_m : 1.0), cells_(new Cell[kCells]()) {
    int col = 0, row = 0;
    if (!world_cell_of(x, y, col, row))
      col = row = 0;
    origin_col_ = col - kSize / 2;
    origin_row_ = row - kSize / 2;
  }

  double cell_size() const { return cell_size_; }
  int origin_col() const { return origin_col_; }
  int origin_row() const { return origin_row_; }
  double origin_x() const { return origin_col_ * cell_size_; }
  double origin_y() const { return origin_row_ * cell_size_; }
  CellRect window() const {
    return {origin_col_, origin_row_, origin_col_ + kSize, origin_row_ + kSize};
  }
  // Cells cleared by the last scroll_to / reset (for tests and statistics).
  int last_cleared() const { return last_cleared_; }

  void set_filler(StripFiller<Cell>* filler) { filler_ = filler; }

  // The one world-to-cell conversion: col = floor(x / cell). False for non-finite or absurd input.
  bool world_cell_of(double x, double y, int& col, int& row) const {
    const double fc = std::floor(x / cell_size_);
    const double fr = std::floor(y / cell_size_);
    // Written so that NaN fails too.
    if (!(std::fabs(fc) < kMaxCellIndex && std::fabs(fr) < kMaxCellIndex))
      return false;
    col = static_cast<int>(fc);
    row = static_cast<int>(fr);
    return true;
  }
  // Western / southern edge and centre of a world cell.
  double cell_min_x(int col) const { return col * cell_size_; }
  double cell_min_y(int row) const { return row * cell_size_; }
  double cell_center_x(int col) const { return (col + 0.5) * cell_size_; }
  double cell_center_y(int row) const { return (row + 0.5) * cell_size_; }

  // origin + kSize cannot overflow (the origin stays within +-2^30), col - origin could.
  bool contains(int col, int row) const {
    return col >= origin_col_ && row >= origin_row_ && col < origin_col_ + kSize &&
           row < origin_row_ + kSize;
  }
  Cell* cell(int col, int row) { return contains(col, row) ? &at_storage(col, row) : nullptr; }
  const Cell* cell(int col, int row) const {
    return contains(col, row) ? &at_storage(col, row) : nullptr;
  }
  Cell* cell_at(double x, double y) {
    int col = 0, row = 0;
    return world_cell_of(x, y, col, row) ? cell(col, row) : nullptr;
  }
  const Cell* cell_at(double x, double y) const {
    int col = 0, row = 0;
    return world_cell_of(x, y, col, row) ? cell(col, row) : nullptr;
  }

  // Keeps the vehicle at (x, y) in cell (kSize/2, kSize/2) of the window. False (and no change)
  // for a position that is not a number or absurdly far away.
  bool scroll_to(double x, double y) {
    int col = 0, row = 0;
    if (!world_cell_of(x, y, col, row))
      return false;
    return scroll_to_cell(col, row);
  }

  // The same for the vehicle's world cell; false (no change) beyond +-2^30 cells.
  bool scroll_to_cell(int vehicle_col, int vehicle_row) {
    constexpr int kLimit = static_cast<int>(kMaxCellIndex);
    if (vehicle_col <= -kLimit || vehicle_col >= kLimit || vehicle_row <= -kLimit ||
        vehicle_row >= kLimit) {
      return false;
    }
    const int nc = vehicle_col - kSize / 2;
    const int nr = vehicle_row - kSize / 2;
    // Both ends may sit near +-2^30, so the difference needs more than an int.
    const long long dc = static_cast<long long>(nc) - origin_col_;
    const long long dr = static_cast<long long>(nr) - origin_row_;
    last_cleared_ = 0;
    if (dc == 0 && dr == 0)
      return true;
    origin_col_ = nc;
    origin_row_ = nr;
    if (dc >= kSize || dc <= -kSize || dr >= kSize || dr <= -kSize) {
      clear(window());
      return true;
    }
    // Entering rows across the full new width, then entering columns over the remaining rows, so
    // each entering cell is cleared (and offered to the filler) exactly once.
    CellRect keep_rows{nc, nr, nc + kSize, nr + kSize};
    if (dr > 0) {
      const int d = static_cast<int>(dr);
      clear({nc, nr + kSize - d, nc + kSize, nr + kSize});
      keep_rows.row1 = nr + kSize - d;
    } else if (dr < 0) {
      const int d = static_cast<int>(dr);
      clear({nc, nr, nc + kSize, nr - d});
      keep_rows.row0 = nr - d;
    }
    const int d = static_cast<int>(dc);
    if (d > 0)
      clear({nc + kSize - d, keep_rows.row0, nc + kSize, keep_rows.row1});
    else if (d < 0)
      clear({nc, keep_rows.row0, nc - d, keep_rows.row1});
    return true;
  }

  // Clears the whole map and centres it on (x, y); every cell is offered to the filler.
  bool reset(double x, double y) {
    int col = 0, row = 0;
    if (!world_cell_of(x, y, col, row))
      return false;
    origin_col_ = col - kSize / 2;
    origin_row_ = row - kSize / 2;
    last_cleared_ = 0;
    clear(window());
    return true;
  }

  CellRect clip(CellRect r) const {
    const CellRect w = window();
    return {std::max(r.col0, w.col0), std::max(r.row0, w.row0), std::min(r.col1, w.col1),
            std::min(r.row1, w.row1)};
  }

  // Calls fn(GridBlock<Cell>) for the at most four wrap-free pieces of `r` (clipped to the map);
  // returns how many there were.
  template <class Fn>
  int for_each_block(CellRect r, Fn&& fn) {
    return blocks(*this, r, fn);
  }
  template <class Fn>
  int for_each_block(CellRect r, Fn&& fn) const {
    return blocks(*this, r, fn);
  }

  // fn(world_col, world_row, Cell&) for every cell of `r` inside the map, block by block.
  template <class Fn>
  void for_each_cell(CellRect r, Fn&& fn) {
    for_each_block(r, [&](const GridBlock<Cell>& b) {
      for (int i = 0; i < b.rows; ++i) {
        Cell* p = b.row(i);
        for (int j = 0; j < b.cols; ++j)
          fn(b.world_col + j, b.world_row + i, p[j]);
      }
    });
  }

  // Writes the map as a north-up raster (row 0 = southern row, as CostGridView expects) through
  // `project(const Cell&) -> Cost`, and returns the view of it.
  template <class Project>
  CostGridView write_raster(std::span<Cost, kCells> out, Project&& project) const {
    write_raster_as<Cost>(out, project);
    return CostGridView{out.data(), kSize, kSize, cell_size_, origin_x(), origin_y()};
  }

  // The same north-up raster in any element type, through `project(const Cell&) -> T` (the
  // operator's confidence and elevation layers, mapping/world_model/map_layers.hpp).
  template <class T, class Project>
  void write_raster_as(std::span<T, kCells> out, Project&& project) const {
    const int sc0 = wrap(origin_col_);
    for (int r = 0; r < kSize; ++r) {
      const Cell* src = cells_.get() + static_cast<std::ptrdiff_t>(wrap(origin_row_ + r)) * kSize;
      T* dst = out.data() + static_cast<std::ptrdiff_t>(r) * kSize;
      for (int c = sc0; c < kSize; ++c)
        *dst++ = project(src[c]);
      for (int c = 0; c < sc0; ++c)
        *dst++ = project(src[c]);
    }
  }

 private:
  static int wrap(int v) {
    const int m = v % kSize;
    return m < 0 ? m + kSize : m;
  }
  Cell& at_storage(int col, int row) const {
    return cells_[static_cast<std::size_t>(wrap(row)) * kSize +
                  static_cast<std::size_t>(wrap(col))];
  }

  // Shared by the const and non-const for_each_block.
  template <class Self, class Fn>
  static int blocks(Self& self, CellRect r, Fn& fn) {
    using C = std::remove_reference_t<decltype(*self.cells_.get())>;
    using Block = GridBlock<std::conditional_t<std::is_const_v<Self>, const C, C>>;
    const CellRect c = self.clip(r);
    if (c.empty())
      return 0;
    // Split each axis where the storage index wraps from kSize-1 to 0.
    const int sc = wrap(c.col0), sr = wrap(c.row0);
    const int w0 = std::min(c.col1 - c.col0, kSize - sc), w1 = c.col1 - c.col0 - w0;
    const int h0 = std::min(c.row1 - c.row0, kSize - sr), h1 = c.row1 - c.row0 - h0;
    const int widths[2] = {w0, w1}, heights[2] = {h0, h1};
    const int scols[2] = {sc, 0}, srows[2] = {sr, 0};
    int count = 0;
    for (int i = 0; i < 2; ++i) {
      if (heights[i] == 0)
        continue;
      for (int j = 0; j < 2; ++j) {
        if (widths[j] == 0)
          continue;
        Block b;
        b.first = self.cells_.get() + static_cast<std::ptrdiff_t>(srows[i]) * kSize + scols[j];
        b.cols = widths[j];
        b.rows = heights[i];
        b.stride = kSize;
        b.world_col = c.col0 + (j == 0 ? 0 : w0);
        b.world_row = c.row0 + (i == 0 ? 0 : h0);
        fn(b);
        ++count;
      }
    }
    return count;
  }

  void clear(CellRect r) {
    for_each_block(r, [&](const GridBlock<Cell>& b) {
      for (int i = 0; i < b.rows; ++i)
        std::fill_n(b.row(i), b.cols, Cell{});
      last_cleared_ += b.cols * b.rows;
      if (filler_ == nullptr)
        return;
      for (int i = 0; i < b.rows; ++i) {
        Cell* p = b.row(i);
        for (int j = 0; j < b.cols; ++j)
          filler_->fill(b.world_col + j, b.world_row + i, p[j]);
      }
    });
  }

  double cell_size_;
  std::unique_ptr<Cell[]> cells_;
  int origin_col_ = 0;
  int origin_row_ = 0;
  int last_cleared_ = 0;
  StripFiller<Cell>* filler_ = nullptr;
};

}  // namespace traverse::mapping
