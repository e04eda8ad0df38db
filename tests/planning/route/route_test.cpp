// Route memory: recording at the spacing into a fixed buffer (full is counted, never grown), loop
// and excursion removal on crafted paths with hand-computed answers, a figure-eight, a path with
// no loops left unchanged, the save/load round trip with the zone checked, rasterisation on a
// small grid checked by hand, and no allocation in recording, cleaning or rasterising.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <initializer_list>
#include <iterator>
#include <memory>
#include <string>
#include <vector>

#include "mapping/memory/map_memory.hpp"
#include "planning/route/map_shortcut_check.hpp"
#include "planning/route/route.hpp"
#include "planning/route/route_clean.hpp"
#include "planning/route/route_memory.hpp"
#include "planning/route/route_raster.hpp"
#include "tests/support/alloc_guard.hpp"
#include "tests/support/temp_dir.hpp"

namespace traverse::planning::route {
namespace {

RoutePoints make_points(std::initializer_list<Point2d> list) {
  RoutePoints points;
  for (const Point2d& p : list)
    points.push_back(p);
  return points;
}

std::vector<std::pair<double, double>> as_pairs(const RoutePoints& points) {
  std::vector<std::pair<double, double>> out;
  for (const Point2d& p : points)
    out.emplace_back(p.x, p.y);
  return out;
}

using Pairs = std::vector<std::pair<double, double>>;

TEST(RouteRecorder, RecordsAtTheSpacing) {
  RouteRecorder recorder;
  recorder.start(18, true);
  EXPECT_TRUE(recorder.record({0.0, 0.0}));
  EXPECT_FALSE(recorder.record({0.3, 0.0}));
  EXPECT_FALSE(recorder.record({0.59, 0.0}));
  EXPECT_TRUE(recorder.record({0.6, 0.0}));
  EXPECT_FALSE(recorder.record({1.0, 0.0}));
  EXPECT_TRUE(recorder.record({1.0, 0.5}));  // 0.64 m from (0.6, 0)
  EXPECT_FALSE(recorder.record({std::nan(""), 0.0}));
  EXPECT_TRUE(recorder.record_final({1.1, 0.5}));  // the goal, however close
  EXPECT_FALSE(recorder.record_final({1.1, 0.5}));
  EXPECT_EQ(as_pairs(recorder.route().points), (Pairs{{0, 0}, {0.6, 0}, {1.0, 0.5}, {1.1, 0.5}}));
  EXPECT_EQ(recorder.route().utm_zone, 18);
  EXPECT_FALSE(recorder.full());
  recorder.start(17, false);
  EXPECT_TRUE(recorder.route().points.empty());
  EXPECT_EQ(recorder.route().utm_zone, 17);
}

TEST(RouteRecorder, FullStopsRecordingAndCounts) {
  RouteRecorder recorder;
  recorder.start(18, true);
  int accepted = 0;
  for (int i = 0; i < 5000; ++i)
    accepted += recorder.record({i * 1.0, 0.0}) ? 1 : 0;
  EXPECT_EQ(accepted, 4096);
  EXPECT_EQ(recorder.route().points.size(), kRouteCapacity);
  EXPECT_EQ(recorder.dropped(), 5000u - 4096u);
  EXPECT_TRUE(recorder.full());
  EXPECT_EQ(recorder.route().points.back().x, 4095.0);
  EXPECT_FALSE(recorder.record_final({9999.0, 0.0}));
  EXPECT_EQ(recorder.dropped(), 5000u - 4096u + 1u);
}

TEST(RouteClean, ReturnToAnEarlierPointCutsTheLoop) {
  // Out east, around a 4 m square back to (4, 0.5), then on to (10, 0).
  RoutePoints points = make_points({{0, 0}, {4, 0}, {8, 0}, {8, 4}, {4, 4}, {4, 0.5}, {10, 0}});
  // At (4,0): (4,0.5) is 0.5 m away after 15.5 m of driving; nothing crosses (4,0)-(8,0).
  EXPECT_EQ(remove_loops(points, CleanParams{}), 1u);
  EXPECT_EQ(as_pairs(points), (Pairs{{0, 0}, {4, 0.5}, {10, 0}}));
}

TEST(RouteClean, CrossingCutsAtTheCrossingPoint) {
  RoutePoints points = make_points({{0, 0}, {10, 0}, {10, 5}, {5, 5}, {5, -5}, {5, -10}});
  // (5,5)-(5,-5) crosses (0,0)-(10,0) at (5,0); the square north of it is cut out.
  EXPECT_EQ(remove_loops(points, CleanParams{}), 1u);
  EXPECT_EQ(as_pairs(points), (Pairs{{0, 0}, {5, 0}, {5, -5}, {5, -10}}));
}

TEST(RouteClean, FigureEightIsCutWhole) {
  // Approach to (6,0), right lobe through the crossing at (8,2), left lobe back to (6,0), away.
  RoutePoints points = make_points({{0, 0}, {6, 0}, {10, 4}, {10, 0}, {6, 4}, {6, 0}, {16, -2}});
  // From (6,0): the crossing at (8,2) (segment 3-4) and the return to (6,0) itself (point 5,
  // farther on) both start here; the farther one wins and takes both lobes.
  EXPECT_EQ(remove_loops(points, CleanParams{}), 1u);
  EXPECT_EQ(as_pairs(points), (Pairs{{0, 0}, {6, 0}, {16, -2}}));

  // The same eight without the return: the lobes end at (6, 2.5), away from the start of the
  // eight, so only the crossing cuts: (6,0) -> (8,2), then on from (6,4).
  points = make_points({{0, 0}, {6, 0}, {10, 4}, {10, 0}, {6, 4}, {6, 2.5}, {2, 2.5}});
  EXPECT_EQ(remove_loops(points, CleanParams{}), 1u);
  EXPECT_EQ(as_pairs(points), (Pairs{{0, 0}, {6, 0}, {8, 2}, {6, 4}, {6, 2.5}, {2, 2.5}}));
}

TEST(RouteClean, ClosedBowTieCollapsesToItsEnd) {
  RoutePoints points = make_points({{0, 0}, {4, 4}, {4, 0}, {0, 4}, {0, 0}});
  EXPECT_EQ(remove_loops(points, CleanParams{}), 1u);
  EXPECT_EQ(as_pairs(points), (Pairs{{0, 0}}));
}

TEST(RouteClean, ExcursionIsReplacedByTheShortcut) {
  // A 3 m detour north around nothing, 2 m wide: 8 m driven where 2 m would do.
  RoutePoints points =
      make_points({{-4, 0}, {-2, 0}, {0, 0}, {0, 3}, {2, 3}, {2, 0}, {4, 0}, {6, 0}});
  CleanParams params;
  params.excursion_max_length_m = 8.0;
  EXPECT_EQ(remove_loops(points, params), 0u);  // (2,0) is 2 m from (0,0): not a return
  // From (0,0): (2,0) after exactly 8 m, straight 2 m, 8 >= 2 x 2; (4,0) would need 10 m > 8.
  // From (-4,0) and (-2,0) the ratio never reaches 2 within 8 m.
  EXPECT_EQ(remove_excursions(points, params), 1u);
  EXPECT_EQ(as_pairs(points), (Pairs{{-4, 0}, {-2, 0}, {0, 0}, {2, 0}, {4, 0}, {6, 0}}));
}

bool refuse_all(const void* context, Point2d, Point2d) {
  ++*static_cast<int*>(const_cast<void*>(context));
  return false;
}

TEST(RouteClean, RefusedShortcutKeepsTheDetour) {
  RoutePoints points =
      make_points({{-4, 0}, {-2, 0}, {0, 0}, {0, 3}, {2, 3}, {2, 0}, {4, 0}, {6, 0}});
  const RoutePoints before = points;
  CleanParams params;
  params.excursion_max_length_m = 8.0;
  int asked = 0;
  const CleanStats stats = clean_route(points, params, refuse_all, &asked);
  EXPECT_TRUE(stats.ok);
  EXPECT_EQ(stats.excursions_removed, 0u);
  EXPECT_EQ(asked, 1);
  EXPECT_EQ(as_pairs(points), as_pairs(before));
}

TEST(RouteClean, MapMemoryRefusesAShortcutThroughAnObstacle) {
  auto memory = std::make_unique<mapping::memory::MapMemory>(
      mapping::memory::map_origin_centred_on(18, true, 0.6, 0.0, 0.0));
  const RoutePoints detour =
      make_points({{-4, 0}, {-2, 0}, {0, 0}, {0, 3}, {2, 3}, {2, 0}, {4, 0}, {6, 0}});
  CleanParams params;
  params.excursion_max_length_m = 8.0;
  MapShortcutCheck check{memory.get()};

  // The shortcut (0,0)-(2,0) runs through world cells 0..3 of row 0. A tree in cell (1,0):
  ASSERT_TRUE(memory->store(1, 0, mapping::kCostLethal, 200));
  RoutePoints points = detour;
  EXPECT_EQ(clean_route(points, params, shortcut_clear_in_map, &check).excursions_removed, 0u);
  EXPECT_EQ(points.size(), 8u);

  // Passable grass there instead: the shortcut is taken.
  ASSERT_TRUE(memory->store(1, 0, 100, 200));
  points = detour;
  EXPECT_EQ(clean_route(points, params, shortcut_clear_in_map, &check).excursions_removed, 1u);
  EXPECT_EQ(points.size(), 6u);

  // Costlier than allowed, and unknown ground when unknown is not accepted.
  check.max_cost = 99;
  points = detour;
  EXPECT_EQ(clean_route(points, params, shortcut_clear_in_map, &check).excursions_removed, 0u);
  memory->clear();
  check.allow_unknown = false;
  points = detour;
  EXPECT_EQ(clean_route(points, params, shortcut_clear_in_map, &check).excursions_removed, 0u);
  check.allow_unknown = true;
  points = detour;
  EXPECT_EQ(clean_route(points, params, shortcut_clear_in_map, &check).excursions_removed, 1u);
}

TEST(RouteClean, LoopsThenExcursions) {
  // A loop (square, back to (4,0.2)), then a detour of 3 m north, 2 m wide.
  RoutePoints points = make_points({{0, 0},
                                    {4, 0},
                                    {8, 0},
                                    {8, 4},
                                    {4, 4},
                                    {4, 0.2},
                                    {10, 0},
                                    {10, 3},
                                    {12, 3},
                                    {12, 0},
                                    {18, 0},
                                    {30, 0}});
  CleanParams params;
  params.excursion_max_length_m = 8.0;
  const CleanStats stats = clean_route(points, params);
  EXPECT_TRUE(stats.ok);
  EXPECT_EQ(stats.loops_removed, 1u);
  EXPECT_EQ(stats.excursions_removed, 1u);
  EXPECT_EQ(stats.points_before, 12u);
  EXPECT_EQ(stats.points_after, 6u);
  EXPECT_EQ(as_pairs(points), (Pairs{{0, 0}, {4, 0.2}, {10, 0}, {12, 0}, {18, 0}, {30, 0}}));
}

TEST(RouteClean, RouteWithoutLoopsIsUnchanged) {
  RouteRecorder recorder;
  recorder.start(18, true);
  for (int i = 0; i <= 1000; ++i)
    recorder.record({i * 0.1, 3.0 * std::sin(i * 0.01)});
  RoutePoints points = recorder.route().points;
  ASSERT_GT(points.size(), 150u);
  const CleanStats stats = clean_route(points);
  EXPECT_TRUE(stats.ok);
  EXPECT_EQ(stats.loops_removed + stats.excursions_removed, 0u);
  EXPECT_EQ(as_pairs(points), as_pairs(recorder.route().points));

  RoutePoints corner = make_points({{0, 0}, {5, 0}, {10, 0}, {10, 5}, {10, 10}});
  EXPECT_EQ(clean_route(corner).points_after, 5u);
}

TEST(RouteClean, InvalidParamsChangeNothing) {
  RoutePoints points = make_points({{0, 0}, {4, 4}, {4, 0}, {0, 4}, {0, 0}});
  CleanParams params;
  params.min_loop_length_m = 1.5;  // under 2 x tolerance
  EXPECT_FALSE(clean_route(points, params).ok);
  EXPECT_EQ(points.size(), 5u);
}

TEST(RouteMemory, SaveLoadRoundTripAndZoneCheck) {
  test::TempDir dir;
  const std::string path = (dir.path() / "route.trvs").string();
  RouteRecorder recorder;
  recorder.start(18, true);
  for (int i = 0; i < 500; ++i)
    recorder.record({500000.0 + i * 0.7, 4000000.0 + 0.3 * i * std::cos(i * 0.05)});
  auto memory = std::make_unique<RouteMemory>();
  const auto saved = memory->save(path, recorder.route());
  ASSERT_TRUE(saved.ok()) << saved.what();

  Route loaded;
  const auto r = memory->load(path, 18, true, loaded);
  ASSERT_TRUE(r.ok()) << r.what();
  EXPECT_EQ(loaded.utm_zone, 18);
  EXPECT_EQ(as_pairs(loaded.points), as_pairs(recorder.route().points));  // bit for bit

  auto refused = memory->load(path, 17, true, loaded);
  EXPECT_EQ(std::string(refused.what()), path + ": refused: UTM zone 18N, this run is in zone 17N");
  EXPECT_TRUE(loaded.points.empty());
  refused = memory->load(path, 18, false, loaded);
  EXPECT_EQ(std::string(refused.what()), path + ": refused: UTM zone 18N, this run is in zone 18S");

  // Damage is reported and leaves no route.
  std::vector<char> bytes;
  {
    std::ifstream in(path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  bytes[rcs::kSavedHeaderSize + 100] ^= 1;
  std::ofstream(path, std::ios::binary | std::ios::trunc)
      .write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  ASSERT_TRUE(memory->load(path, 18, true, loaded).error == rcs::SavedError::kPayloadChecksum);
  EXPECT_TRUE(loaded.points.empty());

  // A checksummed file with a count that does not match its size, and one that is not a position.
  std::vector<std::byte> payload(kRouteMetaSize + kRoutePointSize);
  payload[0] = std::byte{18};
  payload[1] = std::byte{1};
  payload[4] = std::byte{2};  // says two points, holds one
  ASSERT_TRUE(rcs::save_file(path, rcs::SavedKind::kRoute, kRoutePayloadVersion, payload).ok());
  EXPECT_EQ(std::string(memory->load(path, 18, true, loaded).what()),
            path + ": refused: 2 points in 32 bytes (at most 4096 points)");
  payload[4] = std::byte{1};
  payload[kRouteMetaSize + 7] = std::byte{0x7F};  // x: exponent all ones -> NaN / infinity
  payload[kRouteMetaSize + 6] = std::byte{0xF0};
  ASSERT_TRUE(rcs::save_file(path, rcs::SavedKind::kRoute, kRoutePayloadVersion, payload).ok());
  EXPECT_EQ(std::string(memory->load(path, 18, true, loaded).what()),
            path + ": refused: point 0 is not a position");
  EXPECT_TRUE(loaded.points.empty());

  Route no_zone;
  EXPECT_EQ(memory->save(path, no_zone).error, rcs::SavedError::kWriteFailed);
}

std::vector<int> raster(std::span<const Point2d> route, const RouteGridWindow& w, double radius) {
  std::vector<std::uint8_t> out(static_cast<std::size_t>(w.cols * w.rows), 0);
  EXPECT_TRUE(rasterise_route(route, w, radius, out));
  return {out.begin(), out.end()};
}

TEST(RouteRaster, SmallGridByHand) {
  constexpr int F = kRouteFar;
  // 5 x 5 cells of 1 m; the route runs along the centre of row 2 from column 0 to column 2.
  RouteGridWindow w{5, 5, 1.0, 1000.0, 2000.0};
  const Point2d route[] = {{1000.5, 2002.5}, {1002.5, 2002.5}};
  // Row 0 first (south). Distances in decimetres: 1 m beside it, sqrt(2) = 1.41 m diagonally
  // past the end, 2 m beyond the 1.5 m radius.
  EXPECT_EQ(raster(route, w, 1.5), (std::vector<int>{F,  F,  F,  F,  F,  //
                                                     10, 10, 10, 14, F,  //
                                                     0,  0,  0,  10, F,  //
                                                     10, 10, 10, 14, F,  //
                                                     F,  F,  F,  F,  F}));
  // A single point, radius 1.2 m: its cell and the four beside it.
  const Point2d point[] = {{1002.5, 2002.5}};
  EXPECT_EQ(raster(point, w, 1.2), (std::vector<int>{F, F,  F,  F,  F,  //
                                                     F, F,  10, F,  F,  //
                                                     F, 10, 0,  10, F,  //
                                                     F, F,  10, F,  F,  //
                                                     F, F,  F,  F,  F}));
  // A diagonal segment through cell centres (0,0)-(4,4): the off-diagonal neighbours lie
  // sqrt(2)/2 = 0.71 m from it.
  const Point2d diagonal[] = {{1000.5, 2000.5}, {1004.5, 2004.5}};
  const auto d = raster(diagonal, w, 0.8);
  EXPECT_EQ(d[0], 0);
  EXPECT_EQ(d[1], 7);
  EXPECT_EQ(d[5], 7);
  EXPECT_EQ(d[2], F);  // 1.41 m
  EXPECT_EQ(d[24], 0);
  // A route that never comes near the window, and no route at all.
  const Point2d far_away[] = {{0.0, 0.0}, {10.0, 0.0}};
  EXPECT_EQ(raster(far_away, w, 2.0), std::vector<int>(25, F));
  EXPECT_EQ(raster({}, w, 2.0), std::vector<int>(25, F));
  // Refused: output too small, radius out of range.
  std::vector<std::uint8_t> small(24, 7);
  EXPECT_FALSE(rasterise_route(route, w, 1.0, small));
  EXPECT_EQ(small[0], 7);
  std::vector<std::uint8_t> out(25);
  EXPECT_FALSE(rasterise_route(route, w, 30.0, out));
  EXPECT_FALSE(rasterise_route(route, w, 0.0, out));
}

TEST(Route, RecordCleanAndRasteriseAllocateNothing) {
  // A coil of about 1000 points with a loop every turn (short enough for qemu).
  auto recorder = std::make_unique<RouteRecorder>();
  auto work = std::make_unique<RoutePoints>();
  std::vector<std::uint8_t> cells(201 * 201);
  const RouteGridWindow window{201, 201, 0.6, -60.0, -60.0};
  int i = 0;
  const auto record_allocations = test::allocations_in_steady_state(10, 2000, [&] {
    if (i == 0)
      recorder->start(18, true);
    const double t = i * 0.05;
    recorder->record({t * 2.0 + 8.0 * std::cos(t), 8.0 * std::sin(t)});  // a looping coil
    ++i;
  });
  EXPECT_EQ(record_allocations, 0u);
  ASSERT_GT(recorder->route().points.size(), 900u);
  std::size_t loops = 0;
  const auto clean_allocations = test::allocations_in_steady_state(1, 2, [&] {
    *work = recorder->route().points;
    loops = clean_route(*work).loops_removed;
    rasterise_route(std::span<const Point2d>(work->data(), work->size()), window, 3.0, cells);
  });
  EXPECT_EQ(clean_allocations, 0u);
  EXPECT_GT(loops, 10u);
  EXPECT_LT(work->size(), recorder->route().points.size());
}

}  // namespace
}  // namespace traverse::planning::route
