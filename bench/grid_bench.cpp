// The ring-indexed scrolling grid of WM1 (200x200 MapCells) against the copying scroll that ROS
// costmap_2d's Costmap2D::updateOrigin does (copy the overlap to a new buffer, reset the whole map,
// copy it back), shifted by 1 and by 10 cells in the same run; and the cost of inserting one frame
// of 20,000 cost points and of fusing the whole grid (paper section 4; DESIGN.md sections 6, 10).
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <random>
#include <span>
#include <string>
#include <vector>

#include "bench/best_time_reporter.hpp"
#include "mapping/cells/map_update.hpp"

namespace traverse::mapping::cells {
namespace {

constexpr int kSize = 200;
constexpr double kCell = 0.2;
constexpr int kFramePoints = 20000;

// costmap_2d's way: origin moves, the overlapping window is copied out into a freshly allocated
// buffer, the whole map is reset to the default, and the window is copied back at its new place.
class CopyingGrid {
 public:
  CopyingGrid() : cells_(new MapCell[kSize * kSize]()) {}

  void update_origin(int new_col, int new_row) {
    const int dx = new_col - col_, dy = new_row - row_;
    const int lower_x = std::clamp(dx, 0, kSize), lower_y = std::clamp(dy, 0, kSize);
    const int upper_x = std::clamp(dx + kSize, 0, kSize),
              upper_y = std::clamp(dy + kSize, 0, kSize);
    const int w = upper_x - lower_x, h = upper_y - lower_y;
    std::unique_ptr<MapCell[]> local(new MapCell[static_cast<std::size_t>(w) * h]);
    for (int r = 0; r < h; ++r)
      std::copy_n(&cells_[(lower_y + r) * kSize + lower_x], w, &local[r * w]);
    std::fill_n(cells_.get(), kSize * kSize, MapCell{});
    const int start_x = lower_x - dx, start_y = lower_y - dy;
    for (int r = 0; r < h; ++r)
      std::copy_n(&local[r * w], w, &cells_[(start_y + r) * kSize + start_x]);
    col_ = new_col;
    row_ = new_row;
  }
  const MapCell& at(int c, int r) const { return cells_[r * kSize + c]; }

 private:
  std::unique_ptr<MapCell[]> cells_;
  int col_ = 0, row_ = 0;
};

void bm_scroll_ours(benchmark::State& state) {
  const int shift = static_cast<int>(state.range(0));
  auto grid = std::make_unique<CellGrid<kSize>>(kCell, 0.0, 0.0);
  int col = 0;
  for (auto _ : state) {
    col += shift;
    grid->scroll_to_cell(col, 0);
    benchmark::DoNotOptimize(grid->cell(col, 0));
    benchmark::ClobberMemory();
  }
}

void bm_scroll_copying(benchmark::State& state) {
  const int shift = static_cast<int>(state.range(0));
  CopyingGrid grid;
  int col = 0;
  for (auto _ : state) {
    col += shift;
    grid.update_origin(col, 0);
    benchmark::DoNotOptimize(&grid.at(kSize / 2, 0));
    benchmark::ClobberMemory();
  }
}

std::vector<CostPoint> frame() {
  // Stereo-like: points in a 90-degree wedge ahead of the vehicle, out to 15 m.
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> range(0.5, 15.0), bearing(-0.78, 0.78);
  std::uniform_int_distribution<int> cost(0, 250), source(0, 3);
  std::vector<CostPoint> points(kFramePoints);
  for (CostPoint& p : points) {
    const double r = range(rng), b = bearing(rng);
    p = {r * std::cos(b), r * std::sin(b), static_cast<Cost>(cost(rng)),
         static_cast<Source>(source(rng))};
  }
  return points;
}

void bm_insert_frame(benchmark::State& state) {
  auto grid = std::make_unique<CellGrid<kSize>>(kCell, 0.0, 0.0);
  const std::vector<CostPoint> points = frame();
  const FusionParams params;
  for (auto _ : state) {
    const InsertStats s = insert_cost_points(*grid, std::span<const CostPoint>(points), params);
    benchmark::DoNotOptimize(s.inserted);
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * kFramePoints);
}

void bm_fuse_grid(benchmark::State& state) {
  auto grid = std::make_unique<CellGrid<kSize>>(kCell, 0.0, 0.0);
  const FusionParams params;
  // Every cell with two or three sources of evidence, so the fusion loop does its full work.
  grid->for_each_cell(grid->window(), [&](int col, int row, MapCell& c) {
    observe(c, Source::kStereo, static_cast<Cost>((col * 7 + row) & 127), params);
    observe(c, Source::kColour, static_cast<Cost>((col + row * 3) & 127), params);
    if ((col + row) % 3 == 0)
      observe(c, Source::kTerrainLearning, 40, params);
  });
  for (auto _ : state) {
    fuse_grid(*grid, params);
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * kSize * kSize);
}

}  // namespace
}  // namespace traverse::mapping::cells

int main(int argc, char** argv) {
  using namespace traverse::mapping::cells;
  benchmark::RegisterBenchmark("scroll_ours", bm_scroll_ours)->Arg(1)->Arg(10);
  benchmark::RegisterBenchmark("scroll_copying", bm_scroll_copying)->Arg(1)->Arg(10);
  benchmark::RegisterBenchmark("insert_frame", bm_insert_frame);
  benchmark::RegisterBenchmark("fuse_grid", bm_fuse_grid);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv))
    return 1;
  traverse::bench::BestTimeReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();

  std::fflush(stdout);
  std::printf("\n");
  const auto& best = reporter.best();
  for (const char* shift : {"1", "10"}) {
    const auto ours = best.find(std::string("scroll_ours/") + shift);
    const auto peer = best.find(std::string("scroll_copying/") + shift);
    if (ours == best.end() || peer == best.end() || ours->second <= 0)
      continue;
    std::printf("ratio grid_scroll_%s = %.4f (ours/peer, lower is better; %.0fx faster)\n", shift,
                ours->second / peer->second, peer->second / ours->second);
  }
  if (const auto it = best.find("insert_frame"); it != best.end())
    std::printf("insert_frame = %.2f ns per point (%d points)\n", it->second / kFramePoints,
                kFramePoints);
  if (const auto it = best.find("fuse_grid"); it != best.end())
    std::printf("fuse_grid = %.2f ns per cell (%d cells)\n", it->second / (kSize * kSize),
                kSize * kSize);
  return 0;
}
