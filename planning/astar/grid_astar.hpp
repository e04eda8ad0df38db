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
    begin_queue(start);
    tag_[s_node] = stamp_ | kHot | kNoParent;
    g_[s_node] = 0.0;
    push_hot(s_node, 0.0, heuristic(start.x, start.y));
    for (;;) {
      const std::uint32_t cell = pop();
      if (cell == kNone)
        break;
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

  // The open list is a bucket queue on f (width delta_) whose lowest bucket is a 4-ary heap
  // ordered exactly by (f, h), so cells come off in the same order as from one big heap: the
  // search stays exact whatever delta_ is, and delta_ only sets how much the heap holds (a few
  // cells instead of the whole frontier). A* with a consistent heuristic pops f in rising order,
  // so the other buckets need no order: each is a doubly linked list through next_/prev_, in a
  // ring of kRing buckets after the current one, and f beyond the ring goes to one overflow list
  // that is sorted out as the ring reaches it. A decrease-key that stays in its bucket (most do)
  // only writes g. Nothing is ever dropped: every cell is in at most one place.
  //
  // Per cell: tag_ holds the search's stamp (high bits), where the cell is (open in a bucket,
  // open in the heap, closed) and the direction of the step that reached it (low 4 bits,
  // kNoParent at the start): a cell whose stamp is old is unseen, so a new search clears nothing.
  // g_ is valid where the stamp is current. prev_ is the heap position while the cell is in the
  // heap, its list link while it is in a bucket.
  static constexpr std::uint32_t kDirMask = 0xF;
  static constexpr std::uint32_t kNoParent = 8;
  static constexpr std::uint32_t kBucketed = 1U << 4;
  static constexpr std::uint32_t kHot = 2U << 4;
  static constexpr std::uint32_t kClosed = 3U << 4;
  static constexpr std::uint32_t kWhereMask = 3U << 4;
  static constexpr std::uint32_t kLowMask = kDirMask | kWhereMask;
  static constexpr std::uint32_t kNone = 0xFFFFFFFFU;
  static constexpr std::uint32_t kRing = 16384;               // a multiple of 64
  static constexpr std::uint32_t kOverflow = kCells + kRing;  // the overflow list's sentinel
  static constexpr std::int64_t kNoBucket = std::numeric_limits<std::int64_t>::max();
  // Buckets per smallest step (h_scale_): most hold one cell or none on the benchmark grids,
  // so the heap is rarely needed (256 measured best of 8..1024); the ring spans 64 such steps.
  static constexpr double kBucketsPerStep = 256.0;

  bool inside(GridCell c) const { return c.x >= 0 && c.y >= 0 && c.x < width_ && c.y < height_; }
  std::int32_t index(GridCell c) const { return c.y * width_ + c.x; }
  static std::uint32_t node_index(int x, int y) {
    return static_cast<std::uint32_t>(y * kWidth + x);
  }

  void begin_search() {
    stamp_ += 1U << 6;
    if (stamp_ == 0) {  // wrapped after 2^26 searches: old stamps could look current
      tags_.fill(0);
      stamp_ = 1U << 6;
    }
    heap_size_ = 0;
  }

  // The bucket width follows the smallest step: h_scale_, or for a Dijkstra search the cheapest
  // passable neighbour of the start. Too wide only fills the heap, too narrow only skips empty
  // buckets or uses the overflow list: neither changes the result.
  void begin_queue(GridCell start) {
    double step = h_scale_;
    if (!(step > 0.0)) {
      step = std::numeric_limits<double>::infinity();
      for (unsigned d = 0; d < 4; ++d) {
        const GridCell n{start.x + kDx[d], start.y + kDy[d]};
        if (inside(n) && factors_[index(n)] > 0.0f)
          step = std::min(step, static_cast<double>(factors_[index(n)]));
      }
      if (!(step < std::numeric_limits<double>::infinity()))
        step = 1.0;
    }
    inv_delta_ = kBucketsPerStep / step;
    occupied_.fill(0);
    next_[kOverflow] = kOverflow;
    prev_[kOverflow] = kOverflow;
    ring_count_ = 0;
    overflow_min_ = kNoBucket;
    current_ = bucket_of(heuristic(start.x, start.y));
  }

  std::int64_t bucket_of(double f) const {
    const double b = f * inv_delta_;
    return b < 0x1p60 ? static_cast<std::int64_t>(b) : std::int64_t{1} << 60;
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
    // Closed neighbours (about half of them behind a wavefront) are dropped from the mask without
    // a branch each: the padding around tag_ makes all eight reads safe.
    const std::uint32_t closed = stamp_ | kClosed;
    for (unsigned d = 0; d < 8; ++d) {
      const std::uint32_t t = tag_[static_cast<std::int64_t>(cell) + kNodeOffset[d]];
      moves &= ~(static_cast<unsigned>((t & ~kDirMask) == closed) << d);
    }
    while (moves != 0) {
      const unsigned d = static_cast<unsigned>(std::countr_zero(moves));
      moves &= moves - 1;
      relax(cell + static_cast<std::uint32_t>(kNodeOffset[d]), x + kDx[d], y + kDy[d], d,
            g0 + kLength[d] * static_cast<double>(f[d]));
    }
  }

  void relax(std::uint32_t n, int nx, int ny, unsigned dir, double g) {
    const std::uint32_t tag = tag_[n];
    if ((tag & ~kLowMask) != stamp_) {  // first seen in this search
      g_[n] = g;
      const double h = heuristic(nx, ny);
      tag_[n] = stamp_ | insert(n, g, h) | dir;
      return;
    }
    // A closed cell (popped) is final: the heuristic is consistent.
    const std::uint32_t where = tag & kWhereMask;
    if (where == kClosed || g >= g_[n])
      return;
    const double h = heuristic(nx, ny);
    const double old_g = g_[n];
    g_[n] = g;
    if (where == kHot) {
      tag_[n] = stamp_ | kHot | dir;
      const std::size_t pos = static_cast<std::size_t>(prev_[n]);
      heap_[pos].f = g + h;  // recomputed: the stored h is rounded to float
      sift_up(pos);
      return;
    }
    const std::int64_t from = bucket_of(old_g + h);
    const std::int64_t to = bucket_of(g + h);
    if (to == from || (from - current_ >= kRing && to - current_ >= kRing)) {
      tag_[n] = stamp_ | kBucketed | dir;  // same list: f is read back from g when it leaves
      if (to - current_ >= kRing)
        overflow_min_ = std::min(overflow_min_, to);  // or the ring could pass it by
      return;
    }
    unlink(n, from);
    tag_[n] = stamp_ | insert(n, g, h) | dir;
  }

  // Puts an open cell where its f belongs; returns kHot or kBucketed.
  std::uint32_t insert(std::uint32_t n, double g, double h) {
    const double f = g + h;
    const std::int64_t b = bucket_of(f);
    if (b <= current_) {  // <: f rounded a hair below the popped cell's
      push_hot(n, f, h);
      return kHot;
    }
    if (b - current_ < kRing) {
      link_ring(n, b);
    } else {
      link(n, kOverflow);
      overflow_min_ = std::min(overflow_min_, b);
    }
    return kBucketed;
  }

  // A ring bucket's list is valid only while its occupied_ bit is set: a search starts by
  // clearing kRing bits, not by resetting kRing sentinels.
  void link_ring(std::uint32_t n, std::int64_t b) {
    const std::uint32_t slot = static_cast<std::uint32_t>(b) & (kRing - 1);
    const std::uint64_t bit = std::uint64_t{1} << (slot & 63);
    std::uint64_t& word = occupied_[slot >> 6];
    ++ring_count_;
    if ((word & bit) != 0) {
      link(n, kCells + slot);
      return;
    }
    word |= bit;
    next_[kCells + slot] = n;
    prev_[kCells + slot] = n;
    next_[n] = kCells + slot;
    prev_[n] = kCells + slot;
  }

  // The first ring bucket at or after `b` whose bit is set (there is one: ring_count_ > 0).
  std::int64_t next_occupied(std::int64_t b) const {
    std::uint32_t slot = static_cast<std::uint32_t>(b) & (kRing - 1);
    std::uint64_t word = occupied_[slot >> 6] & (~std::uint64_t{0} << (slot & 63));
    std::uint32_t w = slot >> 6;
    while (word == 0) {
      w = (w + 1) & (kRing / 64 - 1);
      word = occupied_[w];
    }
    const std::uint32_t found = w * 64 + static_cast<std::uint32_t>(std::countr_zero(word));
    return b + ((found - slot) & (kRing - 1));
  }

  void link(std::uint32_t n, std::uint32_t sentinel) {
    const std::uint32_t first = next_[sentinel];
    next_[n] = first;
    prev_[n] = sentinel;
    prev_[first] = n;
    next_[sentinel] = n;
  }
  void unlink(std::uint32_t n, std::int64_t bucket) {
    const std::uint32_t p = prev_[n];
    const std::uint32_t q = next_[n];
    next_[p] = q;
    prev_[q] = p;
    if (bucket - current_ < kRing)
      --ring_count_;
  }

  double f_of(std::uint32_t c) const {
    return g_[c] + heuristic(static_cast<int>(c % kWidth), static_cast<int>(c / kWidth));
  }

  // Takes the best open cell off the list (kNone when none is left); it is closed from then on.
  std::uint32_t pop() {
    while (heap_size_ == 0) {
      if (ring_count_ == 0) {
        if (overflow_min_ == kNoBucket)
          return kNone;
        current_ = overflow_min_;
      } else {
        current_ = next_occupied(current_ + 1);
      }
      if (overflow_min_ < current_ + kRing)
        sort_overflow();
      const std::uint32_t only = drain(current_);
      if (only != kNone) {  // a bucket of one (the usual case): no heap needed
        tag_[only] = (tag_[only] & ~kWhereMask) | kClosed;
        return only;
      }
    }
    const std::uint32_t top = heap_[0].cell;
    tag_[top] = (tag_[top] & ~kWhereMask) | kClosed;
    --heap_size_;
    if (heap_size_ > 0)
      sift_down(heap_[heap_size_]);
    return top;
  }

  // The current bucket's cells go into the heap, in exact order from now on; a lone cell is
  // returned instead (kNone otherwise), as it is the best by itself.
  std::uint32_t drain(std::int64_t b) {
    const std::uint32_t slot = static_cast<std::uint32_t>(b) & (kRing - 1);
    const std::uint64_t bit = std::uint64_t{1} << (slot & 63);
    if ((occupied_[slot >> 6] & bit) == 0)
      return kNone;
    occupied_[slot >> 6] &= ~bit;
    const std::uint32_t sentinel = kCells + slot;
    std::uint32_t c = next_[sentinel];
    if (c != sentinel && next_[c] == sentinel) {
      --ring_count_;
      return c;
    }
    while (c != sentinel) {
      const std::uint32_t following = next_[c];
      const int x = static_cast<int>(c % kWidth);
      const int y = static_cast<int>(c / kWidth);
      const double h = heuristic(x, y);
      push_hot(c, g_[c] + h, h);
      tag_[c] = (tag_[c] & ~kWhereMask) | kHot;
      --ring_count_;
      c = following;
    }
    return kNone;
  }

  // Overflow cells whose bucket the ring now covers move into it (rare: only where one step
  // costs more than kRing / kBucketsPerStep smallest steps).
  void sort_overflow() {
    std::int64_t still = kNoBucket;
    std::uint32_t c = next_[kOverflow];
    while (c != kOverflow) {
      const std::uint32_t following = next_[c];
      const std::int64_t b = bucket_of(f_of(c));
      if (b - current_ < kRing) {
        next_[prev_[c]] = following;
        prev_[following] = prev_[c];
        link_ring(c, b);
      } else {
        still = std::min(still, b);
      }
      c = following;
    }
    overflow_min_ = still;
  }

  // The lowest bucket: a 4-ary heap (half the depth of a binary one; the four children share a
  // cache line). It holds at most one entry per cell, so kCells entries always suffice.
  void push_hot(std::uint32_t cell, double f, double h) {
    const std::size_t pos = heap_size_++;
    heap_[pos] = HeapEntry{f, static_cast<float>(h), cell};
    sift_up(pos);
  }

  static constexpr std::size_t kArity = 4;

  // Bitwise & and | rather than && and ||: the comparisons are unpredictable, so the compiler
  // should evaluate all of them without branching.
  static bool before(const HeapEntry& a, const HeapEntry& b) {
    return (a.f < b.f) | ((a.f == b.f) & (a.h < b.h));
  }

  void place(std::size_t pos, const HeapEntry& e) {
    heap_[pos] = e;
    prev_[e.cell] = static_cast<std::uint32_t>(pos);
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

  static constexpr std::int64_t kPad = kWidth + 1;  // one row and a cell either side
  std::array<std::uint32_t, kCells + 2 * kPad> tags_{};
  std::uint32_t* const tag_ = tags_.data() + kPad;
  std::array<double, kCells> g_{};
  std::array<std::uint32_t, kCells + kRing + 1> next_{};  // then the buckets' sentinels
  std::array<std::uint32_t, kCells + kRing + 1> prev_{};  // or the heap position
  std::array<HeapEntry, kCells> heap_{};
  std::array<std::uint64_t, kRing / 64> occupied_{};  // ring buckets whose list is valid
  std::array<std::ptrdiff_t, 8> factor_offset_{};
  std::size_t heap_size_ = 0;
  std::uint32_t stamp_ = 0;  // generation << 6
  int width_ = 0;
  int height_ = 0;
  const float* factors_ = nullptr;
  double h_scale_ = 1.0;
  double inv_delta_ = 1.0;    // buckets per unit of f
  std::int64_t current_ = 0;  // the bucket the heap holds
  std::int64_t overflow_min_ = kNoBucket;
  std::uint32_t ring_count_ = 0;  // cells in the ring's lists
  GridCell goal_{};
};

}  // namespace traverse::planning::astar
