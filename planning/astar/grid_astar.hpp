// GridAStar: the BG2 A* planner's search on a fixed-size 8-connected grid (paper section 5;
// DESIGN.md section 7). One search serves both the Moving AI benchmark rules (every passable cell
// costs 1) and the terrain grid from the cost table: the caller supplies a per-cell step
// multiplier, kBlocked for cells that may never be entered.
//
// Every array is a member sized for kWidth x kHeight, so the object is large (about 36 bytes per
// cell): create it once at start-up (static storage or make_unique). search() allocates nothing,
// throws nothing and reports errors as values.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>

namespace traverse::planning::astar {

// A multiplier at or above this marks a cell that may not be entered.
inline constexpr float kBlocked = std::numeric_limits<float>::infinity();
inline constexpr double kSqrt2 = 1.41421356237309504880;

constexpr bool is_passable(float factor) {
  return factor < kBlocked;
}

struct GridCell {
  std::int32_t x = 0;  // column
  std::int32_t y = 0;  // row
  friend constexpr bool operator==(GridCell, GridCell) = default;
};

// The cost of a step is its length (1 straight, sqrt(2) diagonal) times the multiplier of the
// cell it enters. `factors` is row-major, width x height, each >= min_factor or kBlocked.
// min_factor scales the octile heuristic: it must not exceed any passable multiplier, or the
// heuristic overestimates and paths may not be optimal (0 turns A* into Dijkstra).
struct StepCosts {
  const float* factors = nullptr;
  int width = 0;
  int height = 0;
  float min_factor = 1.0f;
};

// The smallest passable multiplier of a grid (start-up or test helper; O(cells)).
inline float min_passable_factor(const float* factors, std::size_t count) {
  float m = kBlocked;
  for (std::size_t i = 0; i < count; ++i)
    m = std::min(m, factors[i]);
  return is_passable(m) ? m : 1.0f;
}

enum class PlanStatus : std::uint8_t {
  kFound,
  kUnreachable,   // searched everything reachable; the goal is not among it
  kStartBlocked,  // the start cell itself is blocked
  kGoalBlocked,   // the goal cell is blocked (nothing searched)
  kOutOfBounds,   // start or goal outside the grid
  kBadGrid,       // null factors, or a size that does not fit this planner
  kPathTooLong,   // found, but the path does not fit the caller's buffer (cost is valid)
};

inline const char* to_string(PlanStatus s) {
  switch (s) {
    case PlanStatus::kFound:
      return "found";
    case PlanStatus::kUnreachable:
      return "unreachable";
    case PlanStatus::kStartBlocked:
      return "start blocked";
    case PlanStatus::kGoalBlocked:
      return "goal blocked";
    case PlanStatus::kOutOfBounds:
      return "start or goal outside the grid";
    case PlanStatus::kBadGrid:
      return "bad grid";
    case PlanStatus::kPathTooLong:
      return "path longer than the buffer";
  }
  return "?";
}

struct PlanResult {
  PlanStatus status = PlanStatus::kBadGrid;
  double cost = 0.0;             // sum of the step costs along the path
  std::size_t path_cells = 0;    // cells on the path, start and goal included (0 when not found)
  std::uint32_t expansions = 0;  // cells taken off the open list
  bool found() const { return status == PlanStatus::kFound || status == PlanStatus::kPathTooLong; }
};

template <int kWidth, int kHeight>
class GridAStar {
  static_assert(kWidth > 0 && kHeight > 0);
  static_assert(static_cast<long long>(kWidth) * kHeight < (1LL << 30), "cell indices are 32-bit");
  static_assert(kWidth <= 65535 && kHeight <= 65535, "the heap keeps coordinates in 16 bits");

 public:
  static constexpr int kCells = kWidth * kHeight;

  GridAStar() = default;
  GridAStar(const GridAStar&) = delete;
  GridAStar& operator=(const GridAStar&) = delete;

  // Writes the path into `path` (start first). A path longer than a non-empty buffer gives
  // kPathTooLong with cost and length still reported; an empty span asks for cost and length only.
  PlanResult search(const StepCosts& grid, GridCell start, GridCell goal,
                    std::span<GridCell> path) {
    PlanResult result;
    if (grid.factors == nullptr || grid.width <= 0 || grid.height <= 0 || grid.width > kWidth ||
        grid.height > kHeight) {
      result.status = PlanStatus::kBadGrid;
      return result;
    }
    width_ = grid.width;
    height_ = grid.height;
    factors_ = grid.factors;
    h_scale_ = std::max(0.0, static_cast<double>(grid.min_factor));
    if (!inside(start) || !inside(goal)) {
      result.status = PlanStatus::kOutOfBounds;
      return result;
    }
    const std::int32_t s = index(start);
    const std::int32_t g = index(goal);
    if (!is_passable(factors_[s])) {
      result.status = PlanStatus::kStartBlocked;
      return result;
    }
    if (!is_passable(factors_[g])) {
      result.status = PlanStatus::kGoalBlocked;
      return result;
    }
    begin_search();
    goal_ = goal;

    touch(s, 0.0, -1);
    push(s, start.x, start.y, heuristic(start.x, start.y));
    while (heap_size_ > 0) {
      const HeapEntry top = pop();
      const std::int32_t cell = top.y * width_ + top.x;
      set_closed(cell);
      ++result.expansions;
      if (cell == g) {
        result.cost = nodes_[cell].g;
        return trace(g, path, result);
      }
      expand(cell, top.x, top.y);
    }
    result.status = PlanStatus::kUnreachable;
    return result;
  }

 private:
  // 16 bytes, so that sifting moves little memory. The cell is kept as x and y so that an
  // expansion needs no integer division to find its neighbours.
  struct HeapEntry {
    double f;
    float h;  // tie-break only: of equal f, the one nearer the goal first (fewer expansions)
    std::uint16_t x;
    std::uint16_t y;
  };

  bool inside(GridCell c) const { return c.x >= 0 && c.y >= 0 && c.x < width_ && c.y < height_; }
  std::int32_t index(GridCell c) const { return c.y * width_ + c.x; }

  // A generation stamp instead of clearing: resetting g, parent and heap position for every cell
  // would cost more than a short search itself (20 bytes per cell). Only the closed bits, 1/64 of
  // a word per cell, are cleared, and only for the cells this search can touch.
  void begin_search() {
    ++generation_;
    if (generation_ == 0) {  // wrapped after 2^32 searches: old stamps could look current
      for (Node& n : nodes_)
        n.stamp = 0;
      generation_ = 1;
    }
    const std::size_t cells = static_cast<std::size_t>(width_) * static_cast<std::size_t>(height_);
    std::fill_n(closed_.begin(), (cells + 63) / 64, std::uint64_t{0});
    heap_size_ = 0;
  }

  bool seen(std::int32_t cell) const { return nodes_[cell].stamp == generation_; }
  bool closed(std::int32_t cell) const {
    return (closed_[static_cast<std::size_t>(cell) >> 6] >> (cell & 63)) & 1U;
  }
  void set_closed(std::int32_t cell) {
    closed_[static_cast<std::size_t>(cell) >> 6] |= std::uint64_t{1} << (cell & 63);
  }
  void touch(std::int32_t cell, double g, std::int32_t parent) {
    nodes_[cell] = Node{g, generation_, -1};
    parent_[cell] = parent;
  }

  // Octile distance times the smallest multiplier: never above the true remaining cost, and
  // consistent (each step costs at least its length times that multiplier), so a closed cell
  // never needs reopening.
  double heuristic(int x, int y) const {
    const int dx = std::abs(x - goal_.x);
    const int dy = std::abs(y - goal_.y);
    const int lo = std::min(dx, dy);
    const int hi = std::max(dx, dy);
    return h_scale_ * (static_cast<double>(hi - lo) + kSqrt2 * static_cast<double>(lo));
  }

  void expand(std::int32_t cell, int x, int y) {
    const double g0 = nodes_[cell].g;
    // Straight neighbours first: their passability also decides the diagonals (no corner cutting).
    bool open_dir[4] = {false, false, false, false};  // -x, +x, -y, +y
    constexpr int kDx[4] = {-1, 1, 0, 0};
    constexpr int kDy[4] = {0, 0, -1, 1};
    for (int d = 0; d < 4; ++d) {
      const int nx = x + kDx[d];
      const int ny = y + kDy[d];
      if (nx < 0 || ny < 0 || nx >= width_ || ny >= height_)
        continue;
      const std::int32_t n = ny * width_ + nx;
      const float f = factors_[n];
      if (!is_passable(f))
        continue;
      open_dir[d] = true;
      relax(n, nx, ny, cell, g0 + static_cast<double>(f));
    }
    for (int sx = 0; sx < 2; ++sx) {
      for (int sy = 2; sy < 4; ++sy) {
        if (!open_dir[sx] || !open_dir[sy])
          continue;
        const int nx = x + kDx[sx];
        const int ny = y + kDy[sy];
        const std::int32_t n = ny * width_ + nx;
        const float f = factors_[n];
        if (!is_passable(f))
          continue;
        relax(n, nx, ny, cell, g0 + kSqrt2 * static_cast<double>(f));
      }
    }
  }

  void relax(std::int32_t n, int nx, int ny, std::int32_t parent, double g) {
    if (!seen(n)) {
      touch(n, g, parent);
      push(n, nx, ny, heuristic(nx, ny));
      return;
    }
    if (closed(n) || g >= nodes_[n].g)
      return;
    nodes_[n].g = g;
    parent_[n] = parent;
    const std::size_t pos = static_cast<std::size_t>(nodes_[n].heap_pos);
    heap_[pos].f = g + heuristic(nx, ny);  // recomputed: the stored h is rounded to float
    sift_up(pos);
  }

  // A 4-ary heap (half the depth of a binary one; the four children share a cache line). It
  // holds at most one entry per cell (decrease-key instead of duplicates), so kCells entries
  // always suffice and nothing is ever dropped.
  void push(std::int32_t cell, int x, int y, double h) {
    const std::size_t pos = heap_size_++;
    heap_[pos] = HeapEntry{nodes_[cell].g + h, static_cast<float>(h), static_cast<std::uint16_t>(x),
                           static_cast<std::uint16_t>(y)};
    sift_up(pos);
  }

  HeapEntry pop() {
    const HeapEntry top = heap_[0];
    nodes_[top.y * width_ + top.x].heap_pos = -1;
    --heap_size_;
    if (heap_size_ > 0) {
      heap_[0] = heap_[heap_size_];
      sift_down(0);
    }
    return top;
  }

  static constexpr std::size_t kArity = 4;

  static bool before(const HeapEntry& a, const HeapEntry& b) {
    return a.f < b.f || (a.f == b.f && a.h < b.h);
  }

  void place(std::size_t pos, const HeapEntry& e) {
    heap_[pos] = e;
    nodes_[e.y * width_ + e.x].heap_pos = static_cast<std::int32_t>(pos);
  }

  void sift_up(std::size_t pos) {
    const HeapEntry e = heap_[pos];
    while (pos > 0) {
      const std::size_t parent = (pos - 1) / kArity;
      if (!before(e, heap_[parent]))
        break;
      place(pos, heap_[parent]);
      pos = parent;
    }
    place(pos, e);
  }

  void sift_down(std::size_t pos) {
    const HeapEntry e = heap_[pos];
    for (;;) {
      const std::size_t first = kArity * pos + 1;
      if (first >= heap_size_)
        break;
      const std::size_t last = std::min(first + kArity, heap_size_);
      std::size_t child = first;
      for (std::size_t c = first + 1; c < last; ++c) {
        if (before(heap_[c], heap_[child]))
          child = c;
      }
      if (!before(heap_[child], e))
        break;
      place(pos, heap_[child]);
      pos = child;
    }
    place(pos, e);
  }

  PlanResult trace(std::int32_t goal, std::span<GridCell> path, PlanResult result) const {
    std::size_t count = 0;
    for (std::int32_t c = goal; c >= 0; c = parent_[c])
      ++count;
    result.path_cells = count;
    if (path.empty()) {
      result.status = PlanStatus::kFound;
      return result;
    }
    if (count > path.size()) {
      result.status = PlanStatus::kPathTooLong;
      return result;
    }
    std::size_t i = count;
    for (std::int32_t c = goal; c >= 0; c = parent_[c])
      path[--i] = GridCell{c % width_, c / width_};
    result.status = PlanStatus::kFound;
    return result;
  }

  // What relax() reads together sits together (one cache line fetch per neighbour); parents are
  // only written there and read once when tracing. Valid only where stamp == generation_.
  struct Node {
    double g;
    std::uint32_t stamp;
    std::int32_t heap_pos;  // -1 when not on the open list
  };
  std::array<Node, kCells> nodes_{};
  std::array<std::int32_t, kCells> parent_{};
  std::array<HeapEntry, kCells> heap_{};
  std::array<std::uint64_t, (kCells + 63) / 64> closed_{};
  std::size_t heap_size_ = 0;
  std::uint32_t generation_ = 0;
  int width_ = 0;
  int height_ = 0;
  const float* factors_ = nullptr;
  double h_scale_ = 1.0;
  GridCell goal_{};
};

}  // namespace traverse::planning::astar
