// The scrolling grid against a plain copying reference over long random move sequences, and exact
// checks of sub-cell carry, full clears, the strip filler, block splitting, conversions at negative
// coordinates, the raster and the absence of allocations (DESIGN.md section 6).
#include "mapping/grid/scrolling_grid.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <set>
#include <utility>
#include <vector>

#include "tests/support/alloc_guard.hpp"

namespace traverse::mapping {
namespace {

struct TestCell {
  std::int32_t value = 0;
};

// What a remembered map would give: a value that depends only on the world cell.
std::int32_t remembered(int col, int row) {
  return col * 7919 + row * 104729 + 1;
}

struct RememberingFiller : StripFiller<TestCell> {
  void fill(int col, int row, TestCell& cell) override {
    EXPECT_EQ(cell.value, 0) << "filler must see a cleared cell";
    cell.value = remembered(col, row);
    ++calls;
  }
  int calls = 0;
};

struct RecordingFiller : StripFiller<TestCell> {
  void fill(int col, int row, TestCell&) override { seen.emplace_back(col, row); }
  std::vector<std::pair<int, int>> seen;
};

// The copying way: a new buffer on every scroll, the overlap copied, the rest reset and filled.
template <int kSize>
class CopyingGrid {
 public:
  CopyingGrid(double cell, double x, double y, bool fill) : cell_(cell), fill_(fill) {
    col0_ = static_cast<int>(std::floor(x / cell)) - kSize / 2;
    row0_ = static_cast<int>(std::floor(y / cell)) - kSize / 2;
    cells_.assign(kSize * kSize, 0);
  }
  void scroll_to(double x, double y) {
    const int nc = static_cast<int>(std::floor(x / cell_)) - kSize / 2;
    const int nr = static_cast<int>(std::floor(y / cell_)) - kSize / 2;
    std::vector<std::int32_t> next(kSize * kSize, 0);
    for (int r = 0; r < kSize; ++r) {
      for (int c = 0; c < kSize; ++c) {
        const int wc = nc + c, wr = nr + r;
        const int oc = wc - col0_, orow = wr - row0_;
        if (oc >= 0 && oc < kSize && orow >= 0 && orow < kSize)
          next[r * kSize + c] = cells_[orow * kSize + oc];
        else if (fill_)
          next[r * kSize + c] = remembered(wc, wr);
      }
    }
    cells_ = std::move(next);
    col0_ = nc;
    row0_ = nr;
  }
  std::int32_t* at(int wc, int wr) {
    const int c = wc - col0_, r = wr - row0_;
    return c >= 0 && c < kSize && r >= 0 && r < kSize ? &cells_[r * kSize + c] : nullptr;
  }
  int col0() const { return col0_; }
  int row0() const { return row0_; }

 private:
  double cell_;
  bool fill_;
  int col0_ = 0, row0_ = 0;
  std::vector<std::int32_t> cells_;
};

template <int kSize>
void compare_with_reference(bool with_filler, std::uint32_t seed, int steps) {
  constexpr double kCell = 0.2;
  ScrollingGrid<TestCell, kSize> grid(kCell, 1.03, -2.11);
  CopyingGrid<kSize> ref(kCell, 1.03, -2.11, with_filler);
  RememberingFiller filler;
  if (with_filler)
    grid.set_filler(&filler);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  double x = 1.03, y = -2.11;
  for (int step = 0; step < steps; ++step) {
    // Moves of every kind: sub-cell, a few cells, near the map side, beyond it; both signs.
    const double kind = unit(rng);
    double scale = 0.1 * kCell;
    if (kind > 0.5)
      scale = 3.0 * kCell;
    if (kind > 0.85)
      scale = kSize * 0.8 * kCell;
    if (kind > 0.95)
      scale = kSize * 2.5 * kCell;
    x += (unit(rng) * 2.0 - 1.0) * scale;
    y += (unit(rng) * 2.0 - 1.0) * scale;
    ASSERT_TRUE(grid.scroll_to(x, y));
    ref.scroll_to(x, y);
    ASSERT_EQ(grid.origin_col(), ref.col0());
    ASSERT_EQ(grid.origin_row(), ref.row0());
    // Writes at random points of the window (and a few just outside it, which must miss).
    for (int w = 0; w < 20; ++w) {
      const int wc = ref.col0() - 2 + static_cast<int>(unit(rng) * (kSize + 4));
      const int wr = ref.row0() - 2 + static_cast<int>(unit(rng) * (kSize + 4));
      TestCell* c = grid.cell(wc, wr);
      std::int32_t* rc = ref.at(wc, wr);
      ASSERT_EQ(c == nullptr, rc == nullptr) << wc << "," << wr;
      if (c != nullptr) {
        c->value = step * 100 + w + 2;
        *rc = c->value;
      }
    }
    for (int r = 0; r < kSize; ++r) {
      for (int c = 0; c < kSize; ++c) {
        const int wc = ref.col0() + c, wr = ref.row0() + r;
        ASSERT_EQ(grid.cell(wc, wr)->value, *ref.at(wc, wr))
            << "step " << step << " cell " << wc << "," << wr;
      }
    }
  }
}

TEST(ScrollingGrid, AgreesWithCopyingReferenceOverRandomMoves) {
  compare_with_reference<16>(false, 1u, 3000);
  compare_with_reference<7>(false, 2u, 3000);
}

TEST(ScrollingGrid, AgreesWithCopyingReferenceWithFiller) {
  compare_with_reference<16>(true, 3u, 3000);
  compare_with_reference<9>(true, 4u, 2000);
}

TEST(ScrollingGrid, SubCellMotionIsCarried) {
  // 0.2 m cells, ten moves of 0.06 m (0.3 cell) from x = 0.05: the vehicle ends at 0.65 m, three
  // cells on; positions are 0.05 + 0.06 k, never within 0.01 m of a cell edge.
  ScrollingGrid<TestCell, 10> grid(0.2, 0.05, 0.0);
  EXPECT_EQ(grid.origin_col(), -5);
  const int expected_cols[10] = {0, 0, 1, 1, 1, 2, 2, 2, 2, 3};  // floor((5 + 6k) / 20)
  double x = 0.05;
  for (int k = 1; k <= 10; ++k) {
    x += 0.06;
    ASSERT_TRUE(grid.scroll_to(x, 0.0));
    EXPECT_EQ(grid.origin_col(), expected_cols[k - 1] - 5) << k;
  }
  EXPECT_EQ(grid.origin_col(), -2);
  EXPECT_DOUBLE_EQ(grid.origin_x(), -0.4);  // an exact number of cells from the first origin
  EXPECT_EQ(grid.origin_row(), -5);
}

TEST(ScrollingGrid, ScrollClearsOnlyEnteringStrips) {
  ScrollingGrid<TestCell, 10> grid(1.0, 0.5, 0.5);  // window cols/rows -5..4
  grid.for_each_cell(grid.window(), [](int, int, TestCell& c) { c.value = 9; });
  ASSERT_TRUE(grid.scroll_to(2.5, -0.5));  // +2 columns, -1 row
  EXPECT_EQ(grid.last_cleared(), 2 * 10 + 1 * 10 - 2);
  int cleared = 0;
  grid.for_each_cell(grid.window(), [&](int col, int row, TestCell& c) {
    const bool entering = col >= 5 || row == -6;
    EXPECT_EQ(c.value, entering ? 0 : 9) << col << "," << row;
    cleared += c.value == 0;
  });
  EXPECT_EQ(cleared, 28);
  ASSERT_TRUE(grid.scroll_to(2.7, -0.1));  // same cell: nothing happens
  EXPECT_EQ(grid.last_cleared(), 0);
}

TEST(ScrollingGrid, ShiftAsLargeAsTheMapClearsItAll) {
  ScrollingGrid<TestCell, 8> grid(0.5, 0.0, 0.0);
  RememberingFiller filler;
  grid.set_filler(&filler);
  grid.for_each_cell(grid.window(), [](int, int, TestCell& c) { c.value = -1; });
  ASSERT_TRUE(grid.scroll_to(4.0, 0.0));  // exactly 8 cells east
  EXPECT_EQ(grid.last_cleared(), 64);
  EXPECT_EQ(filler.calls, 64);
  grid.for_each_cell(grid.window(), [](int col, int row, TestCell& c) {
    EXPECT_EQ(c.value, remembered(col, row));
  });
  filler.calls = 0;
  ASSERT_TRUE(grid.scroll_to(3.9, -500.0));  // far south, one column back
  EXPECT_EQ(filler.calls, 64);
}

TEST(ScrollingGrid, FillerSeesExactlyTheEnteringCells) {
  ScrollingGrid<TestCell, 6> grid(1.0, 0.0, 0.0);  // window -3..2
  RecordingFiller filler;
  grid.set_filler(&filler);
  ASSERT_TRUE(grid.scroll_to(-2.0, 1.0));  // two columns west, one row north
  std::set<std::pair<int, int>> expected;
  for (int row = -2; row <= 3; ++row) {
    for (int col = -5; col <= 0; ++col) {
      if (col <= -4 || row == 3)
        expected.emplace(col, row);
    }
  }
  const std::set<std::pair<int, int>> seen(filler.seen.begin(), filler.seen.end());
  EXPECT_EQ(seen.size(), filler.seen.size()) << "a cell was filled twice";
  EXPECT_EQ(seen, expected);
}

TEST(ScrollingGrid, RectangleSplitsIntoAtMostFourBlocksCoveringIt) {
  ScrollingGrid<TestCell, 10> grid(1.0, 0.0, 0.0);
  ASSERT_TRUE(grid.scroll_to(3.0, 7.0));  // origin (-2, 2): storage wraps at world col/row 0, 10
  EXPECT_EQ(grid.origin_col(), -2);
  EXPECT_EQ(grid.origin_row(), 2);
  struct Case {
    CellRect rect;
    int blocks;
  };
  const Case cases[] = {
      {{-2, 2, 8, 12}, 4},      // the whole window: both axes wrap
      {{1, 3, 5, 6}, 1},        // inside one storage quadrant
      {{-1, 3, 2, 6}, 2},       // crosses world col 0 (storage col 9 -> 0)
      {{1, 8, 3, 11}, 2},       // crosses world row 10
      {{-1, 9, 1, 11}, 4},      // crosses both
      {{-50, -50, 50, 50}, 4},  // clipped to the window
      {{20, 20, 30, 30}, 0},    // outside
      {{3, 3, 3, 9}, 0},        // empty
  };
  for (const Case& c : cases) {
    std::set<std::pair<int, int>> covered;
    int total = 0;
    const int n = grid.for_each_block(c.rect, [&](const GridBlock<TestCell>& b) {
      for (int i = 0; i < b.rows; ++i) {
        for (int j = 0; j < b.cols; ++j) {
          // The block's memory must be the cell of that world index.
          EXPECT_EQ(&b.row(i)[j], grid.cell(b.world_col + j, b.world_row + i));
          covered.emplace(b.world_col + j, b.world_row + i);
          ++total;
        }
      }
    });
    EXPECT_EQ(n, c.blocks) << c.rect.col0 << "," << c.rect.row0;
    const CellRect clipped = grid.clip(c.rect);
    EXPECT_EQ(total, clipped.cells());
    EXPECT_EQ(static_cast<int>(covered.size()), clipped.cells());
  }
}

TEST(ScrollingGrid, JumpBetweenTheFarEndsIsAFullClear) {
  // From just inside +2^30 cells to just inside -2^30: the shift needs more than an int (UBSan
  // would report an overflow) and must clear everything.
  ScrollingGrid<TestCell, 8> grid(1.0, 0.0, 0.0);
  constexpr int kFar = (1 << 30) - 1;
  ASSERT_TRUE(grid.scroll_to_cell(kFar, kFar));
  EXPECT_EQ(grid.last_cleared(), 64);
  ASSERT_TRUE(grid.scroll_to_cell(-kFar, -kFar));
  EXPECT_EQ(grid.last_cleared(), 64);
  EXPECT_EQ(grid.origin_col(), -kFar - 4);
  EXPECT_NE(grid.cell(-kFar, -kFar), nullptr);
  EXPECT_FALSE(grid.scroll_to_cell(kFar + 1, 0));
}

TEST(ScrollingGrid, ConversionsAtNegativeCoordinates) {
  ScrollingGrid<TestCell, 4> grid(0.2, -0.9, -0.9);
  int col = 0, row = 0;
  ASSERT_TRUE(grid.world_cell_of(-0.01, -0.2, col, row));
  EXPECT_EQ(col, -1);  // floor, not truncation
  EXPECT_EQ(row, -1);
  ASSERT_TRUE(grid.world_cell_of(-0.21, 0.0, col, row));
  EXPECT_EQ(col, -2);
  EXPECT_EQ(row, 0);
  EXPECT_DOUBLE_EQ(grid.cell_center_x(-2), -0.3);
  EXPECT_DOUBLE_EQ(grid.cell_min_y(-1), -0.2);
  // Vehicle at (-0.9, -0.9) is world cell (-5, -5); the 4-cell window is -7..-4.
  EXPECT_EQ(grid.origin_col(), -7);
  EXPECT_EQ(grid.origin_row(), -7);
  EXPECT_DOUBLE_EQ(grid.origin_x(), -1.4);
  EXPECT_NE(grid.cell_at(-1.39, -0.61), nullptr);
  EXPECT_EQ(grid.cell_at(-1.39, -0.6), nullptr);  // row -3: just outside
  EXPECT_EQ(grid.cell_at(-1.41, -1.0), nullptr);
  EXPECT_EQ(grid.cell(-7, -7), grid.cell_at(-1.3, -1.3));
  EXPECT_FALSE(grid.world_cell_of(std::nan(""), 0.0, col, row));
  EXPECT_FALSE(grid.scroll_to(1e300, 0.0));
  EXPECT_FALSE(grid.scroll_to(0.0, -std::numeric_limits<double>::infinity()));
  EXPECT_FALSE(grid.scroll_to_cell(std::numeric_limits<int>::min(), 0));
  EXPECT_EQ(grid.cell(std::numeric_limits<int>::max(), -7), nullptr);
  EXPECT_EQ(grid.cell(-7, std::numeric_limits<int>::min()), nullptr);
  EXPECT_EQ(grid.origin_col(), -7);  // refused positions change nothing
  const ScrollingGrid<TestCell, 4> lost(0.2, std::nan(""), 1.0);
  EXPECT_EQ(lost.origin_col(), -2);  // a start position that is not a number centres on 0, 0
}

TEST(ScrollingGrid, RasterIsNorthUpFromTheSouthWestCorner) {
  ScrollingGrid<TestCell, 4> grid(0.5, 0.0, 0.0);
  ASSERT_TRUE(grid.scroll_to(1.2, -0.3));  // vehicle cell (2, -1): window cols 0..3, rows -3..0
  grid.for_each_cell(grid.window(), [](int col, int row, TestCell& c) {
    c.value = (row + 3) * 10 + col;  // 0..33
  });
  std::array<Cost, 16> raster{};
  const CostGridView view = grid.write_raster(
      std::span<Cost, 16>(raster), [](const TestCell& c) { return static_cast<Cost>(c.value); });
  EXPECT_EQ(view.cols, 4);
  EXPECT_DOUBLE_EQ(view.origin_x, 0.0);
  EXPECT_DOUBLE_EQ(view.origin_y, -1.5);
  EXPECT_EQ(raster[0], 0);    // south-west
  EXPECT_EQ(raster[3], 3);    // south-east
  EXPECT_EQ(raster[12], 30);  // north-west
  EXPECT_EQ(view.at(2, 1), 12);
  EXPECT_EQ(view.at_point(1.2, -0.3), 22);  // the vehicle's own cell, read back through the view
}

TEST(ScrollingGrid, ScrollAndWritesAllocateNothing) {
  ASSERT_TRUE(test::allocation_counting_active());  // else a zero below would prove nothing
  ScrollingGrid<TestCell, 200> grid(0.2, 0.0, 0.0);
  RememberingFiller filler;
  grid.set_filler(&filler);
  std::array<Cost, 200 * 200> raster{};
  double x = 0.0;
  int i = 0;
  const auto allocations = test::allocations_in_steady_state(5, 200, [&] {
    x += 0.37;
    ++i;
    grid.scroll_to(x, (i % 7) * 0.9 - 3.0);
    if (TestCell* c = grid.cell_at(x + 1.0, 0.0))
      c->value = i;
    grid.for_each_cell(
        {grid.origin_col(), grid.origin_row(), grid.origin_col() + 30, grid.origin_row() + 30},
        [&](int, int, TestCell& c) { c.value += 1; });
    if (i % 50 == 0)
      grid.scroll_to(x + 1000.0, 0.0);
    grid.write_raster(std::span<Cost, 200 * 200>(raster),
                      [](const TestCell& c) { return static_cast<Cost>(c.value & 0xff); });
  });
  EXPECT_EQ(allocations, 0u);
}

}  // namespace
}  // namespace traverse::mapping
