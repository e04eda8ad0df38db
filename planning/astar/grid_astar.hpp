// GridAStar: the BG2 A* planner's search on a fixed-size 8-connected grid (paper section 5;
// DESIGN.md section 7). One search serves both the Moving AI benchmark rules (every passable cell
// costs 1) and the terrain grid from the cost table: the caller supplies a per-cell step
// multiplier, kBlocked for cells that may never be entered.
//
// Every array is a member sized for kWidth x kHeight, so the object is large (about 32 bytes per
// cell): create it once at start-up (static storage or make_unique). search() allocates nothing,
// throws nothing and reports errors as values.
#pragma once

#include <algorithm>
#include <array>
#include <bit>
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
    // Neighbour offsets in the caller's row-major array; its stride is only known now.
    const std::ptrdiff_t w = width_;
    factor_offset_ = {-1, 1, -w, w, -w - 1, -w + 1, w - 1, w + 1};

    const std::uint32_t s_node = node_index(start.x, start.y);
    const std::uint32_t g_node = node_index(goal.x, goal.y);
    tag_[s_node] = stamp_ | kNoParent;
    g_[s_node] = 0.0;
    pos_[s_node] = -1;
    push(s_node, 0.0, heuristic(start.x, start.y));
    while (heap_size_ > 0) {
      const std::uint32_t cell = pop();
      ++result.expansions;
      if (cell == g_node) {
        result.cost = g_[cell];
        return trace(goal, path, result);
      }
      expand(cell);
    }
    result.status = PlanStatus::kUnreachable;
    return result;
  }

 private:
  // Directions: 0..3 straight (-x, +x, -y, +y), 4..7 diagonal. A diagonal is legal only when
  // both straight cells it passes are passable (no corner cutting): kCorners names them.
  static constexpr int kDx[8] = {-1, 1, 0, 0, -1, 1, -1, 1};
  static constexpr int kDy[8] = {0, 0, -1, 1, -1, -1, 1, 1};
  static constexpr unsigned kCorners[4] = {0b0101, 0b0110, 0b1001, 0b1010};
  static constexpr double kLength[8] = {1.0, 1.0, 1.0, 1.0, kSqrt2, kSqrt2, kSqrt2, kSqrt2};
  // Internal arrays use the compile-time stride kWidth, not the grid's width: neighbour offsets
  // are constants and x, y come back from an index by a cheap constant division.
  static constexpr std::int32_t kNodeOffset[8] = {-1,          1,           -kWidth,    kWidth,
                                                  -kWidth - 1, -kWidth + 1, kWidth - 1, kWidth + 1};

  // 16 bytes, so that sifting moves little memory.
  struct HeapEntry {
    double f;
    float h;  // tie-break only: of equal f, the one nearer the goal first (fewer expansions)
    std::uint32_t cell;  // node index (stride kWidth)
  };

  // Per cell, in three arrays (structure of arrays: a cache line holds 16 tags or positions):
  // tag_ is the search's stamp (high bits) with the direction of the step that reached the cell
  // (low 4 bits, kNoParent at the start), so the parent needs no array of its own, and a cell
  // whose stamp is old is simply unseen: a new search clears nothing. g_ and pos_ (heap
  // position, >= 0 on the open list, -1 otherwise: closed once seen and popped) are valid only
  // where the stamp is current. The heap updates pos_ at every move: kept apart from g_, the
  // open list's positions stay few cache lines.
  static constexpr std::uint32_t kDirBits = 4;
  static constexpr std::uint32_t kDirMask = (1U << kDirBits) - 1;
  static constexpr std::uint32_t kNoParent = 8;

  bool inside(GridCell c) const { return c.x >= 0 && c.y >= 0 && c.x < width_ && c.y < height_; }
  std::int32_t index(GridCell c) const { return c.y * width_ + c.x; }
  static std::uint32_t node_index(int x, int y) {
    return static_cast<std::uint32_t>(y * kWidth + x);
  }

  void begin_search() {
    stamp_ += 1U << kDirBits;
    if (stamp_ == 0) {  // wrapped after 2^28 searches: old stamps could look current
      tag_.fill(0);
      stamp_ = 1U << kDirBits;
    }
    heap_size_ = 0;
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

  void expand(std::uint32_t cell) {
    const int x = static_cast<int>(cell % kWidth);
    const int y = static_cast<int>(cell / kWidth);
    // The neighbours' records are the cache misses that dominate on a grid this size: ask for
    // all three rows at once, before the factor loads and branches below serialise them.
    for (const std::int32_t off : {-kWidth - 1, -kWidth + 1, -1, 1, kWidth - 1, kWidth + 1}) {
      // Clamped: on the border a row above or below lies outside the arrays.
      const std::int64_t n = std::clamp<std::int64_t>(std::int64_t{cell} + off, 0, kCells - 1);
      __builtin_prefetch(tag_.data() + n);
      __builtin_prefetch(g_.data() + n);
    }
    const double g0 = g_[cell];
    const float* here = factors_ + index(GridCell{x, y});
    // The legal moves as a bit mask: straight ones first (inside and passable), then the
    // diagonals whose two corner cells are both open. Only the set bits are relaxed.
    float f[8];
    f[0] = x > 0 ? here[-1] : kBlocked;
    f[1] = x + 1 < width_ ? here[1] : kBlocked;
    f[2] = y > 0 ? here[factor_offset_[2]] : kBlocked;
    f[3] = y + 1 < height_ ? here[factor_offset_[3]] : kBlocked;
    unsigned moves = 0;
    for (unsigned d = 0; d < 4; ++d)
      moves |= static_cast<unsigned>(is_passable(f[d])) << d;
    for (unsigned d = 4; d < 8; ++d) {
      if ((moves & kCorners[d - 4]) != kCorners[d - 4])
        continue;  // a corner is blocked or outside: then so is the diagonal, unread
      f[d] = here[factor_offset_[d]];
      moves |= static_cast<unsigned>(is_passable(f[d])) << d;
    }
    while (moves != 0) {
      const unsigned d = static_cast<unsigned>(std::countr_zero(moves));
      moves &= moves - 1;
      relax(cell + static_cast<std::uint32_t>(kNodeOffset[d]), x + kDx[d], y + kDy[d], d,
            g0 + kLength[d] * static_cast<double>(f[d]));
    }
  }

  void relax(std::uint32_t n, int nx, int ny, unsigned dir, double g) {
    if ((tag_[n] & ~kDirMask) != stamp_) {  // first seen in this search
      tag_[n] = stamp_ | dir;
      g_[n] = g;
      push(n, g, heuristic(nx, ny));
      return;
    }
    // A closed cell (seen, off the open list) is final: the heuristic is consistent.
    if (g >= g_[n] || pos_[n] < 0)
      return;
    g_[n] = g;
    tag_[n] = stamp_ | dir;
    const std::size_t pos = static_cast<std::size_t>(pos_[n]);
    heap_[pos].f = g + heuristic(nx, ny);  // recomputed: the stored h is rounded to float
    sift_up(pos);
  }

  // A 4-ary heap (half the depth of a binary one; the four children share a cache line). It
  // holds at most one entry per cell (decrease-key instead of duplicates), so kCells entries
  // always suffice and nothing is ever dropped.
  void push(std::uint32_t cell, double g, double h) {
    const std::size_t pos = heap_size_++;
    heap_[pos] = HeapEntry{g + h, static_cast<float>(h), cell};
    sift_up(pos);
  }

  // Takes the best cell off the open list; it is closed from then on (pos_ -1).
  std::uint32_t pop() {
    const std::uint32_t top = heap_[0].cell;
    pos_[top] = -1;
    --heap_size_;
    if (heap_size_ > 0)
      sift_down(heap_[heap_size_]);
    return top;
  }

  static constexpr std::size_t kArity = 4;

  // Bitwise & and | rather than && and ||: the comparisons are unpredictable, so the compiler
  // should evaluate all of them without branching.
  static bool before(const HeapEntry& a, const HeapEntry& b) {
    return (a.f < b.f) | ((a.f == b.f) & (a.h < b.h));
  }

  void place(std::size_t pos, const HeapEntry& e) {
    heap_[pos] = e;
    pos_[e.cell] = static_cast<std::int32_t>(pos);
  }

  void sift_up(std::size_t pos) { sift_up(pos, heap_[pos]); }
  void sift_up(std::size_t pos, const HeapEntry e) {
    while (pos > 0) {
      const std::size_t parent = (pos - 1) / kArity;
      if (!before(e, heap_[parent]))
        break;
      place(pos, heap_[parent]);
      pos = parent;
    }
    place(pos, e);
  }

  // Re-inserts `e` (the former last entry) after the root was taken. The former last entry is
  // nearly always among the worst, so instead of comparing it at every level the hole left by
  // the root first moves down along the best children to a leaf, then `e` rises from there
  // (one comparison per level saved, as in std::pop_heap).
  void sift_down(const HeapEntry e) {
    std::size_t pos = 0;
    const std::size_t size = heap_size_;
    for (;;) {
      const std::size_t first = kArity * pos + 1;
      if (first >= size)
        break;
      std::size_t child = first;
      if (first + kArity <= size) {  // all four children exist: the common case, unrolled
        const std::size_t a = before(heap_[first + 1], heap_[first]) ? first + 1 : first;
        const std::size_t b = before(heap_[first + 3], heap_[first + 2]) ? first + 3 : first + 2;
        child = before(heap_[b], heap_[a]) ? b : a;
      } else {
        for (std::size_t c = first + 1; c < size; ++c) {
          if (before(heap_[c], heap_[child]))
            child = c;
        }
      }
      place(pos, heap_[child]);
      pos = child;
    }
    sift_up(pos, e);
  }

  // Walks back from the goal along the stored step directions.
  PlanResult trace(GridCell goal, std::span<GridCell> path, PlanResult result) const {
    std::size_t count = 1;
    for (GridCell c = goal; !is_start(c); c = parent_of(c))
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
    GridCell c = goal;
    for (; !is_start(c); c = parent_of(c))
      path[--i] = c;
    path[0] = c;
    result.status = PlanStatus::kFound;
    return result;
  }
  std::uint32_t dir_of(GridCell c) const { return tag_[node_index(c.x, c.y)] & kDirMask; }
  bool is_start(GridCell c) const { return dir_of(c) == kNoParent; }
  GridCell parent_of(GridCell c) const {
    const std::uint32_t d = dir_of(c);
    return GridCell{c.x - kDx[d], c.y - kDy[d]};
  }

  std::array<std::uint32_t, kCells> tag_{};
  std::array<double, kCells> g_{};
  std::array<std::int32_t, kCells> pos_{};
  std::array<HeapEntry, kCells> heap_{};
  std::array<std::ptrdiff_t, 8> factor_offset_{};
  std::size_t heap_size_ = 0;
  std::uint32_t stamp_ = 0;  // generation << kDirBits
  int width_ = 0;
  int height_ = 0;
  const float* factors_ = nullptr;
  double h_scale_ = 1.0;
  GridCell goal_{};
};

}  // namespace traverse::planning::astar
