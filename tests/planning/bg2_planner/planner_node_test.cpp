// PlannerNode in lockstep (DESIGN.md sections 1, 3 and 7; paper section 5): a wall with a gap on
// the 201x201 planner grid is passed through the gap, in local coordinates for a rotated
// transform worked by hand; a map change replans, an unchanged map does not, a changing map at
// most at 5 Hz; a goal beyond the grid is planned to the border cell on the straight line; a
// remembered route is loaded and chosen when cheaper, refused when blocked, a damaged file is
// reported and ignored; kSaveRoute cleans and saves the driven route; with no path round a seen
// wall the plan crosses it only when unblock_if_no_path is set, never a bumper hit; a cycle
// allocates nothing. Through the background saver: the saved route is the synchronous save byte for
// byte and the plans are the same, a failure is reported in a later cycle, a checkpoint holds the
// route as recorded when it was taken, and nothing allocates.
#include "planning/bg2_planner/planner_node.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <memory>
#include <string>
#include <vector>

#include "planning/route/route_memory.hpp"
#include "tests/support/alloc_guard.hpp"
#include "tests/support/local_channel.hpp"
#include "tests/support/temp_dir.hpp"

namespace traverse::planning::nodes {
namespace {

using traverse::test::LocalChannel;
constexpr rcs::Nanos kStep = 100 * rcs::kNanosPerMilli;
constexpr double kOx = 600000.0;  // grid origin (UTM zone 17 north)
constexpr double kOy = 4500000.0;
constexpr double kCell = 0.6;
constexpr int kN = msg::kPlannerGridSize;
constexpr int kWallCol = 120;

double cx(int col) {
  return kOx + (col + 0.5) * kCell;
}
double cy(int row) {
  return kOy + (row + 0.5) * kCell;
}

class PlannerLockstep : public ::testing::Test {
 protected:
  void SetUp() override { make_node(PlannerNodeConfig{}); }

  void make_node(PlannerNodeConfig config, rcs::BackgroundSaver* saver = nullptr,
                 const std::string& route_name = "route.trvs") {
    config.route_file = (dir_.path() / route_name).string();
    node_ = std::make_unique<PlannerNode>(config);
    if (saver != nullptr) {
      ASSERT_TRUE(node_->use_saver(*saver));
    }
    node_->bind_command(command_.reader());
    node_->bind(grid_.reader(), pose_.reader(), waypoints_.writer());
    waypoints_reader_ = waypoints_.reader();
    hash_reader_ = waypoints_.reader();
    ASSERT_TRUE(node_->set_goal(msg::GoalArgs{cx(140), cy(100), 17, true}));
  }
  void start() { command(rcs::CommandVerb::kStart); }
  void command(rcs::CommandVerb verb) {
    rcs::NodeCommand c;
    c.serial = ++serial_;
    c.verb = verb;
    command_.writer().write(c);
  }

  // A free grid with a lethal wall at column 120, open at rows [gap_lo, gap_hi].
  void wall(int gap_lo, int gap_hi) {
    std::fill(std::begin(grid_msg_->cells), std::end(grid_msg_->cells), std::uint8_t{0});
    for (int row = 0; row < kN; ++row) {
      if (row < gap_lo || row > gap_hi)
        grid_msg_->cells[row * kN + kWallCol] = mapping::kCostLethal;
    }
    publish_grid();
  }
  void publish_grid() {
    grid_msg_->origin_x_m = kOx;
    grid_msg_->origin_y_m = kOy;
    grid_msg_->cell_size_m = kCell;
    grid_msg_->utm_zone = 17;
    grid_msg_->north = 1;
    grid_msg_->generation = ++grid_generation_;
    grid_msg_->stamp_ns = now_;
    grid_.writer().write(*grid_msg_);
  }

  void cycle() {
    msg::GlobalPose p;
    p.stamp_ns = now_;
    p.easting_m = east_;
    p.northing_m = north_;
    p.yaw_rad = 0.0;
    p.transform_x_m = transform_.x;
    p.transform_y_m = transform_.y;
    p.transform_yaw_rad = transform_.yaw;
    p.utm_zone = 17;
    p.north = 1;
    p.valid = 1;
    p.gps_ok = 1;
    p.last_fix_ns = now_;
    pose_.writer().write(p);
    node_->run_cycle(rcs::CycleContext{now_, kStep, now_ + kStep, cycle_});
    now_ += kStep;
    ++cycle_;
    if (msg::WaypointList list; hash_reader_.read(list).is_new()) {
      // FNV-1a over every list published: two runs that plan alike hash alike.
      for (std::size_t i = 0; i < sizeof list; ++i)
        plans_hash_ =
            (plans_hash_ ^ reinterpret_cast<const std::uint8_t*>(&list)[i]) * 1099511628211ull;
    }
  }
  // Back to the start, for a second run of the same node in the same test.
  void rewind() {
    now_ = 10 * rcs::kNanosPerSecond;
    cycle_ = 0;
    east_ = cx(100);
    north_ = cy(100);
    plans_hash_ = 14695981039346656037ull;
  }
  void drive_to(double x, double y, const std::function<void()>& each = {}) {
    const double sx = east_, sy = north_;
    const int steps = static_cast<int>(std::ceil(std::hypot(x - sx, y - sy) / 0.2));
    for (int i = 1; i <= steps; ++i) {
      east_ = sx + (x - sx) * i / steps;
      north_ = sy + (y - sy) * i / steps;
      cycle();
      if (each)
        each();
    }
  }
  // East 10 m, a 4 m square loop to the north back to (x0 + 10, y0), east 10 m more.
  void drive_loop(const std::function<void()>& each = {}) {
    const double x0 = cx(100), y0 = cy(100);
    cycle();  // recording starts at the start position
    drive_to(x0 + 10, y0, each);
    drive_to(x0 + 10, y0 + 4, each);
    drive_to(x0 + 6, y0 + 4, each);
    drive_to(x0 + 6, y0 + 0.2, each);
    drive_to(x0 + 10, y0 + 0.2, each);
    drive_to(x0 + 20, y0, each);
  }
  bool read_list(msg::WaypointList& out) { return waypoints_reader_.read(out).is_new(); }
  // Allocations over 40 cycles after 5 warm-up ones, the vehicle creeping east and the grid
  // republished every other cycle (so that each of those plans).
  std::uint64_t steady_state_allocations() {
    int i = 0;
    return traverse::test::allocations_in_steady_state(5, 40, [&] {
      if (++i % 2 == 0)
        publish_grid();
      east_ += 0.05;
      cycle();
    });
  }
  // A free grid with a wall the cameras saw (cost 250: blocked at 200, not lethal) at column 120,
  // open at rows [gap_lo, gap_hi] (an empty range: no gap).
  void seen_wall(int gap_lo, int gap_hi) {
    std::fill(std::begin(grid_msg_->cells), std::end(grid_msg_->cells), std::uint8_t{0});
    for (int row = 0; row < kN; ++row) {
      if (row < gap_lo || row > gap_hi)
        grid_msg_->cells[row * kN + kWallCol] = 250;
    }
    publish_grid();
  }
  // Starts the node and runs one cycle: the list it published.
  msg::WaypointList plan_once() {
    start();
    cycle();
    msg::WaypointList list;
    EXPECT_TRUE(read_list(list));
    return list;
  }
  // As shipped: seen walls (200 and up) blocked, and the unblocked retry on or off.
  void make_node_blocking_at_200(bool unblock) {
    PlannerNodeConfig config;
    config.cost_table.blocked_cost = 200;
    config.cost_table.unblock_if_no_path = unblock;
    make_node(config);
  }

  mapping::Point2d global_of(const msg::Waypoint& w) const {
    return transform_.to_global(mapping::Point2d{w.x_m, w.y_m});
  }
  mapping::Cost cost_at(mapping::Point2d g) const {
    const mapping::CostGridView v{grid_msg_->cells, kN, kN, kCell, kOx, kOy};
    return v.at_point(g.x, g.y);
  }
  // Where the waypoint polyline crosses the wall's column centre line (NaN if never).
  double crossing_y(const msg::WaypointList& list) const {
    const double x = cx(kWallCol);
    for (std::size_t i = 1; i < list.count; ++i) {
      const mapping::Point2d a = global_of(list.points[i - 1]);
      const mapping::Point2d b = global_of(list.points[i]);
      if ((a.x - x) * (b.x - x) <= 0.0 && a.x != b.x)
        return a.y + (b.y - a.y) * (x - a.x) / (b.x - a.x);
    }
    return std::nan("");
  }

  route::Route route_through(int gap_row) const {
    route::Route r;
    r.utm_zone = 17;
    r.north = true;
    r.points.push_back({cx(100), cy(100)});
    r.points.push_back({cx(kWallCol), cy(gap_row)});
    r.points.push_back({cx(140), cy(100)});
    return r;
  }

  traverse::test::TempDir dir_;
  std::unique_ptr<PlannerNode> node_;
  LocalChannel<rcs::NodeCommand> command_;
  LocalChannel<msg::PlannerGrid> grid_;
  LocalChannel<msg::GlobalPose> pose_;
  LocalChannel<msg::WaypointList> waypoints_;
  rcs::ChannelReader<msg::WaypointList> waypoints_reader_;
  rcs::ChannelReader<msg::WaypointList> hash_reader_;
  std::unique_ptr<msg::PlannerGrid> grid_msg_ = std::make_unique<msg::PlannerGrid>();
  std::uint64_t grid_generation_ = 0;
  std::uint32_t serial_ = 0;
  rcs::Nanos now_ = 10 * rcs::kNanosPerSecond;
  std::uint64_t cycle_ = 0;
  double east_ = cx(100);
  double north_ = cy(100);
  std::uint64_t plans_hash_ = 14695981039346656037ull;
  // Local frame rotated a quarter turn: global = R(90 deg) * local + (x, y).
  mapping::FrameTransform transform_{kOx + 0.3, kOy + 0.3, M_PI / 2, 17, true};
};

TEST_F(PlannerLockstep, WallWithGapIsPassedThroughTheGapInLocalCoordinates) {
  wall(140, 142);
  start();
  cycle();
  msg::WaypointList list;
  ASSERT_TRUE(read_list(list));
  EXPECT_EQ(node_->last_outcome(), PlanOutcome::kPlanned);
  EXPECT_EQ(list.generation, 1u);
  EXPECT_EQ(list.source, msg::PathSource::kPlanner);
  ASSERT_GE(list.count, 90u);  // round the wall: at least 2 x 41 rows of 0.6 m
  // Hand-worked: with yaw 90 deg, local = (dy, -dx) from (kOx + 0.3, kOy + 0.3). The goal
  // (cx(140), cy(100)) is dx = 84, dy = 60 away; the vehicle's cell centre dx = dy = 60.
  EXPECT_NEAR(list.goal_x_m, 60.0, 1e-3);
  EXPECT_NEAR(list.goal_y_m, -84.0, 1e-3);
  EXPECT_NEAR(list.points[0].x_m, 60.0, 1e-3);
  EXPECT_NEAR(list.points[0].y_m, -60.0, 1e-3);
  EXPECT_NEAR(list.points[list.count - 1].x_m, 60.0, 1e-3);
  EXPECT_NEAR(list.points[list.count - 1].y_m, -84.0, 1e-3);
  for (std::size_t i = 0; i < list.count; ++i)
    EXPECT_LT(cost_at(global_of(list.points[i])), mapping::kCostLethal) << "waypoint " << i;
  for (std::size_t i = 1; i < list.count; ++i) {
    const double step = std::hypot(list.points[i].x_m - list.points[i - 1].x_m,
                                   list.points[i].y_m - list.points[i - 1].y_m);
    EXPECT_LE(step, 0.6 + 1e-3);
  }
  const double y = crossing_y(list);
  EXPECT_GE(y, kOy + 140 * kCell);
  EXPECT_LT(y, kOy + 143 * kCell);
  EXPECT_GT(list.path_cost, 0.0f);
}

TEST_F(PlannerLockstep, MapChangeReplansAndAnUnchangedMapDoesNot) {
  wall(140, 142);
  start();
  msg::WaypointList list;
  for (int i = 0; i < 20; ++i)
    cycle();
  ASSERT_TRUE(read_list(list));
  EXPECT_EQ(list.generation, 1u);  // two seconds on the path with the same map: one plan
  EXPECT_EQ(node_->counters().plans, 1u);
  EXPECT_EQ(node_->last_reason(), waypoints::ReplanReason::kNone);

  // The gap moves south: the next cycle replans through the new gap.
  wall(60, 62);
  cycle();
  ASSERT_TRUE(read_list(list));
  EXPECT_EQ(list.generation, 2u);
  EXPECT_EQ(node_->last_reason(), waypoints::ReplanReason::kMapChanged);
  const double y = crossing_y(list);
  EXPECT_GE(y, kOy + 60 * kCell);
  EXPECT_LT(y, kOy + 63 * kCell);

  // A map that changes every 100 ms is planned at most every 200 ms (5 Hz).
  const std::uint64_t before = node_->counters().plans;
  for (int i = 0; i < 20; ++i) {
    publish_grid();
    cycle();
  }
  EXPECT_EQ(node_->counters().plans - before, 10u);
  ASSERT_TRUE(read_list(list));
  EXPECT_EQ(list.generation, 2u + 10u);
}

TEST_F(PlannerLockstep, GoalBeyondTheGridIsPlannedToTheBorderOnTheStraightLine) {
  wall(0, kN - 1);  // no wall
  // From the vehicle's cell centre, 300 m east and 90 m north: the line leaves the east edge
  // (x = 120.6 m from the origin) at t = 60.3 / 300, y = 60.3 + 90 t = 78.39 m, row 130.
  ASSERT_TRUE(node_->set_goal(msg::GoalArgs{cx(100) + 300.0, cy(100) + 90.0, 17, true}));
  start();
  cycle();
  msg::WaypointList list;
  ASSERT_TRUE(read_list(list));
  EXPECT_EQ(node_->last_goal_cell(), (astar::GridCell{200, 130}));
  EXPECT_EQ(node_->counters().goal_clipped, 1u);
  const mapping::Point2d last = global_of(list.points[list.count - 1]);
  EXPECT_NEAR(last.x, cx(200), 1e-3);
  EXPECT_NEAR(last.y, cy(130), 1e-3);
  // The message still names the real goal, in the local frame: (dy, -dx) from the transform.
  EXPECT_NEAR(list.goal_x_m, cy(100) + 90.0 - transform_.y, 1e-2);
  EXPECT_NEAR(list.goal_y_m, -(cx(100) + 300.0 - transform_.x), 1e-2);
}

TEST_F(PlannerLockstep, NoPathPublishesAnEmptyListSoTheFollowerStops) {
  wall(kN, kN);  // a wall with no gap
  start();
  cycle();
  msg::WaypointList list;
  ASSERT_TRUE(read_list(list));
  EXPECT_EQ(node_->last_outcome(), PlanOutcome::kNoPath);
  EXPECT_EQ(node_->last_search().status, astar::PlanStatus::kUnreachable);
  EXPECT_EQ(list.count, 0u);
  EXPECT_EQ(list.source, msg::PathSource::kNone);
  EXPECT_EQ(list.generation, 1u);
}

// Session 12: white lime read as drops closed the last metres to lime_path's goal at seed 4, and
// the vehicle stood 2.8 m short of it for a minute until the supervisor gave up.
TEST_F(PlannerLockstep, NoPathRoundASeenWallCrossesItWhenUnblockingIsOn) {
  make_node_blocking_at_200(true);
  seen_wall(kN, kN);
  const msg::WaypointList list = plan_once();
  EXPECT_EQ(node_->last_outcome(), PlanOutcome::kPlanned);
  EXPECT_EQ(node_->last_search().status, astar::PlanStatus::kFound);
  EXPECT_EQ(node_->counters().unblocked_plans, 1u);
  ASSERT_GT(list.count, 0u);
  // Straight across, in line with the goal (row 100): every row of the wall costs the same.
  const double y = crossing_y(list);
  EXPECT_GE(y, cy(99) - kCell / 2);
  EXPECT_LE(y, cy(101) + kCell / 2);
}

TEST_F(PlannerLockstep, NoPathRoundASeenWallStopsWhenUnblockingIsOff) {
  make_node_blocking_at_200(false);
  seen_wall(kN, kN);
  const msg::WaypointList list = plan_once();
  EXPECT_EQ(node_->last_outcome(), PlanOutcome::kNoPath);
  EXPECT_EQ(node_->counters().unblocked_plans, 0u);
  EXPECT_EQ(list.count, 0u);
}

TEST_F(PlannerLockstep, UnblockingNeverCrossesABumperHit) {
  make_node_blocking_at_200(true);
  wall(kN, kN);  // lethal from edge to edge
  const msg::WaypointList list = plan_once();
  EXPECT_EQ(node_->last_outcome(), PlanOutcome::kNoPath);
  EXPECT_EQ(node_->last_search().status, astar::PlanStatus::kUnreachable);
  EXPECT_EQ(node_->counters().unblocked_plans, 0u);
  EXPECT_EQ(list.count, 0u);
}

TEST_F(PlannerLockstep, AWallWithAGapIsNotCrossedWhenUnblockingIsOn) {
  make_node_blocking_at_200(true);
  seen_wall(140, 142);
  const msg::WaypointList list = plan_once();
  EXPECT_EQ(node_->counters().unblocked_plans, 0u);
  const double y = crossing_y(list);
  EXPECT_GE(y, cy(140) - kCell / 2);
  EXPECT_LE(y, cy(142) + kCell / 2);
}

TEST_F(PlannerLockstep, ABlockedOwnCellDoesNotStopThePlan) {
  // A bumper hit marks the vehicle's own cell lethal. With blocked_cost below 251 (as shipped)
  // even cost 250 is blocked, so the planner must charge its own finite escape step there.
  PlannerNodeConfig config;
  config.cost_table.blocked_cost = 200;
  make_node(config);
  wall(0, kN - 1);                                          // no wall: every row open
  grid_msg_->cells[100 * kN + 100] = mapping::kCostLethal;  // the vehicle's cell
  grid_msg_->cells[100 * kN + 101] = 220;                   // and a blocked cell ahead of it
  publish_grid();
  start();
  cycle();
  msg::WaypointList list;
  ASSERT_TRUE(read_list(list));
  EXPECT_EQ(node_->last_search().status, astar::PlanStatus::kFound);
  EXPECT_EQ(node_->last_outcome(), PlanOutcome::kPlanned);
  EXPECT_GT(list.count, 0u);
}

TEST_F(PlannerLockstep, BlockedGoalCellIsReplacedByTheNearestPassableCell) {
  wall(0, kN - 1);
  grid_msg_->cells[100 * kN + 140] = mapping::kCostLethal;  // the goal's own cell
  publish_grid();
  start();
  cycle();
  msg::WaypointList list;
  ASSERT_TRUE(read_list(list));
  // Four cells at distance 1; the search order (south row first) takes (140, 99).
  EXPECT_EQ(node_->last_goal_cell(), (astar::GridCell{140, 99}));
  const mapping::Point2d last = global_of(list.points[list.count - 1]);
  EXPECT_NEAR(last.x, cx(140), 1e-3);
  EXPECT_NEAR(last.y, cy(99), 1e-3);
}

TEST_F(PlannerLockstep, RememberedRouteIsLoadedAndChosenWhenCheaper) {
  route::RouteMemory memory;
  const std::string path = (dir_.path() / "previous.trvs").string();
  ASSERT_TRUE(memory.save(path, route_through(141)).ok());
  const rcs::SavedResult loaded = node_->load_route(path, 17, true);
  ASSERT_TRUE(loaded.ok()) << loaded.what();
  ASSERT_EQ(node_->remembered_route().points.size(), 3u);
  wall(140, 142);
  start();
  cycle();
  msg::WaypointList list;
  ASSERT_TRUE(read_list(list));
  // Two straight legs of sqrt(20^2 + 41^2) cells (54.7 m) against A*'s 8-connected 59 m.
  EXPECT_EQ(list.source, msg::PathSource::kRoute);
  EXPECT_EQ(node_->last_outcome(), PlanOutcome::kPlanned);
  const waypoints::WaypointResult& r = node_->last_result();
  EXPECT_NEAR(r.route_cost.length_m, 2 * std::hypot(20.0, 41.0) * kCell, 1e-6);
  EXPECT_LE(r.route_cost.cost * 0.9, r.planner_cost.cost);
  EXPECT_FALSE(r.route_cost.blocked());
  const double y = crossing_y(list);
  EXPECT_NEAR(y, cy(141), 0.31);
  EXPECT_EQ(node_->last_status().module[3] & 8, 8);  // route loaded
}

TEST_F(PlannerLockstep, RememberedRouteThroughANewObstacleIsNotFollowed) {
  route::RouteMemory memory;
  const std::string path = (dir_.path() / "previous.trvs").string();
  ASSERT_TRUE(memory.save(path, route_through(141)).ok());
  ASSERT_TRUE(node_->load_route(path, 17, true).ok());
  wall(60, 62);  // the remembered gap is closed this time
  start();
  cycle();
  msg::WaypointList list;
  ASSERT_TRUE(read_list(list));
  EXPECT_EQ(list.source, msg::PathSource::kPlanner);
  EXPECT_TRUE(node_->last_result().route_cost.blocked());
  const double y = crossing_y(list);
  EXPECT_GE(y, kOy + 60 * kCell);
  EXPECT_LT(y, kOy + 63 * kCell);
}

TEST_F(PlannerLockstep, DamagedOrMissingRouteFileIsReportedAndIgnored) {
  const std::string damaged = dir_.write("damaged.trvs", "TRVS this is not a route file at all");
  const rcs::SavedResult bad = node_->load_route(damaged, 17, true);
  EXPECT_FALSE(bad.ok());
  EXPECT_NE(std::string(bad.what()).find("damaged.trvs"), std::string::npos) << bad.what();
  EXPECT_TRUE(node_->remembered_route().points.empty());
  const rcs::SavedResult missing =
      node_->load_route((dir_.path() / "none.trvs").string(), 17, true);
  EXPECT_EQ(missing.error, rcs::SavedError::kMissing);
  // Another zone's route is refused too.
  route::RouteMemory memory;
  const std::string other = (dir_.path() / "other.trvs").string();
  route::Route r = route_through(141);
  r.utm_zone = 18;
  ASSERT_TRUE(memory.save(other, r).ok());
  EXPECT_FALSE(node_->load_route(other, 17, true).ok());
  EXPECT_TRUE(node_->remembered_route().points.empty());
  wall(140, 142);
  start();
  cycle();
  msg::WaypointList list;
  ASSERT_TRUE(read_list(list));
  EXPECT_EQ(list.source, msg::PathSource::kPlanner);
}

TEST_F(PlannerLockstep, SaveRouteCleansAndSavesTheDrivenRoute) {
  wall(0, kN - 1);
  start();
  const double x0 = cx(100), y0 = cy(100);
  drive_loop();
  ASSERT_GT(node_->recorder().route().points.size(), 40u);
  command(msg::kSaveRoute);
  cycle();
  EXPECT_EQ(node_->last_status().echo_verb, msg::kSaveRoute);
  EXPECT_EQ(node_->last_status().echo_serial, serial_);
  ASSERT_EQ(node_->last_status().state, rcs::NodeState::kDone) << node_->last_save().what();
  EXPECT_EQ(node_->counters().routes_saved, 1u);
  EXPECT_GE(node_->last_clean().loops_removed, 1u);

  route::RouteMemory memory;
  route::Route back;
  const rcs::SavedResult loaded =
      memory.load((dir_.path() / "route.trvs").string(), 17, true, back);
  ASSERT_TRUE(loaded.ok()) << loaded.what();
  ASSERT_GE(back.points.size(), 2u);
  EXPECT_NEAR(back.points[0].x, x0, 1e-9);
  EXPECT_NEAR(back.points[back.points.size() - 1].x, x0 + 20, 1e-9);
  for (std::size_t i = 0; i < back.points.size(); ++i)
    EXPECT_LT(back.points[i].y - y0, 1.0) << "point " << i << " is on the loop";
  // Planning went on while recording: the node keeps executing after the verb.
  const std::uint64_t plans = node_->counters().plans;
  wall(0, kN - 1);
  cycle();
  cycle();
  cycle();
  EXPECT_GT(node_->counters().plans, plans);
}

TEST_F(PlannerLockstep, SaveRouteWithoutAFileIsAnError) {
  PlannerNodeConfig config;
  make_node(config);
  // make_node always sets a file; a node with none:
  config.route_file.clear();
  PlannerNode bare(config);
  LocalChannel<rcs::NodeCommand> commands;
  bare.bind_command(commands.reader());
  commands.writer().write(rcs::NodeCommand{5, msg::kSaveRoute, 0, {}});
  bare.run_cycle(rcs::CycleContext{now_, kStep, now_ + kStep, 0});
  EXPECT_EQ(bare.last_status().state, rcs::NodeState::kError);
  EXPECT_EQ(bare.last_status().error_code,
            static_cast<std::uint32_t>(msg::PlannerError::kNoRouteFile));
  EXPECT_EQ(bare.last_status().echo_serial, 5u);
}

TEST_F(PlannerLockstep, GoalCommandSetsTheGoal) {
  wall(0, kN - 1);
  start();
  cycle();
  command(msg::kSetGoal);  // a command without a zone is refused
  cycle();
  EXPECT_EQ(node_->last_status().state, rcs::NodeState::kError);
  rcs::NodeCommand c = msg::make_goal_command(++serial_, msg::GoalArgs{cx(100), cy(150), 17, true});
  command_.writer().write(c);
  cycle();
  EXPECT_EQ(node_->last_status().state, rcs::NodeState::kDone);
  msg::WaypointList list;
  ASSERT_TRUE(read_list(list));
  const mapping::Point2d last = global_of(list.points[list.count - 1]);
  EXPECT_NEAR(last.x, cx(100), 1e-3);
  EXPECT_NEAR(last.y, cy(150), 1e-3);
}

// The largest distance of a waypoint from the straight line through the first and the last.
double off_line_m(const msg::WaypointList& list) {
  const msg::Waypoint a = list.points[0];
  const msg::Waypoint b = list.points[list.count - 1];
  const double dx = b.x_m - a.x_m, dy = b.y_m - a.y_m;
  const double length = std::hypot(dx, dy);
  double worst = 0.0;
  for (std::size_t i = 0; i < list.count; ++i)
    worst = std::max(
        worst,
        std::abs((list.points[i].x_m - a.x_m) * dy - (list.points[i].y_m - a.y_m) * dx) / length);
  return worst;
}

// Issue 30 item 3: toward a goal at 22.5 degrees (29 cells east, 12 north) the grid path runs
// straight, then diagonal, metres off the line where it bends; pulled taut it is the line itself,
// heading bias and all, and the waypoints lie on it every 0.6 m.
TEST_F(PlannerLockstep, AGoalAt22Point5DegreesIsPlannedStraightWhenTaut) {
  for (const bool taut : {false, true}) {
    SCOPED_TRACE(taut ? "taut" : "grid path");
    PlannerNodeConfig config;
    config.cost_table.taut_path = taut;
    make_node(config);
    ASSERT_TRUE(node_->set_goal(msg::GoalArgs{cx(129), cy(112), 17, true}));
    wall(0, kN);  // no wall
    const msg::WaypointList list = plan_once();
    ASSERT_EQ(node_->last_search().status, astar::PlanStatus::kFound);
    ASSERT_GE(list.count, 2u);
    const double length = 0.6 * std::hypot(29.0, 12.0);
    if (taut) {
      EXPECT_EQ(node_->last_taut().points, 2u);
      EXPECT_LT(off_line_m(list), 1e-3);
      EXPECT_EQ(list.count, static_cast<std::size_t>(std::ceil(length / 0.6)) + 1);
      EXPECT_EQ(node_->counters().taut_cells_removed, node_->last_search().path_cells - 2);
    } else {
      EXPECT_EQ(node_->last_taut().points, 0u);
      EXPECT_GT(off_line_m(list), 1.5);
      EXPECT_GT(list.count, static_cast<std::size_t>(std::ceil(length / 0.6)) + 2);
    }
  }
}

// Taut round the wall: still through the gap, never over a lethal cell, in fewer waypoints.
TEST_F(PlannerLockstep, ATautPathStillPassesTheWallThroughItsGap) {
  wall(140, 142);
  const std::uint16_t grid_count = plan_once().count;
  PlannerNodeConfig config;
  config.cost_table.taut_path = true;
  make_node(config);
  wall(140, 142);
  const msg::WaypointList list = plan_once();
  EXPECT_LT(list.count, grid_count);
  EXPECT_GE(node_->last_taut().points, 3u);
  EXPECT_LE(node_->last_taut().cost_after, node_->last_taut().cost_before);
  for (std::size_t i = 0; i < list.count; ++i)
    EXPECT_LT(cost_at(global_of(list.points[i])), mapping::kCostLethal) << "waypoint " << i;
  const double y = crossing_y(list);
  EXPECT_GE(y, kOy + 140 * kCell);
  EXPECT_LT(y, kOy + 143 * kCell);
}

TEST_F(PlannerLockstep, NoAllocationsPerCycleWhenTaut) {
  PlannerNodeConfig config;
  config.cost_table.taut_path = true;
  make_node(config);
  wall(140, 142);
  start();
  EXPECT_EQ(steady_state_allocations(), 0u);
  EXPECT_GT(node_->counters().plans, 15u);
  EXPECT_GT(node_->counters().taut_cells_removed, 1000u);
}

TEST_F(PlannerLockstep, NoAllocationsPerCycleWhenUnblocking) {
  make_node_blocking_at_200(true);
  seen_wall(kN, kN);
  start();
  EXPECT_EQ(steady_state_allocations(), 0u);
  EXPECT_GT(node_->counters().unblocked_plans, 15u);
}

TEST_F(PlannerLockstep, NoAllocationsPerCycle) {
  wall(140, 142);
  start();
  EXPECT_EQ(steady_state_allocations(), 0u);
  EXPECT_GT(node_->counters().plans, 15u);
}

std::vector<char> read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::uint32_t status_u32(const rcs::NodeStatus& s, std::size_t offset) {
  std::uint32_t v = 0;
  std::memcpy(&v, s.module + offset, sizeof v);
  return v;
}

constexpr rcs::Nanos kFlushWait = 20 * rcs::kNanosPerSecond;

TEST_F(PlannerLockstep, TheSaversRouteIsTheSynchronousSaveAndThePlansAreTheSame) {
  wall(0, kN - 1);
  make_node(PlannerNodeConfig{}, nullptr, "sync.trvs");
  start();
  drive_loop();
  command(msg::kSaveRoute);
  cycle();
  ASSERT_EQ(node_->last_status().state, rcs::NodeState::kDone) << node_->last_save().what();
  const std::uint64_t sync_plans = plans_hash_;

  // Again with the saver and a checkpoint every second, in a second node from the start.
  rewind();
  rcs::BackgroundSaver saver;
  PlannerNodeConfig config;
  config.checkpoint_period_s = 1.0;
  make_node(config, &saver, "bg.trvs");
  std::string error;
  ASSERT_TRUE(saver.start(error)) << error;
  start();
  // Lockstep cycles are far faster than the disk: let each checkpoint finish, as in real time.
  drive_loop([&] { EXPECT_TRUE(saver.flush(kFlushWait)); });
  command(msg::kSaveRoute);
  cycle();
  const std::uint64_t bg_plans = plans_hash_;
  EXPECT_EQ(node_->last_status().state, rcs::NodeState::kExec) << "queued, not written yet";
  EXPECT_TRUE(node_->save_in_flight());
  ASSERT_TRUE(saver.flush(kFlushWait));
  cycle();
  ASSERT_EQ(node_->last_status().state, rcs::NodeState::kDone) << node_->last_save().what();
  EXPECT_EQ(node_->last_status().echo_verb, msg::kSaveRoute);
  EXPECT_EQ(node_->counters().routes_saved, 1u);
  EXPECT_EQ(status_u32(node_->last_status(), 32), 1u);
  EXPECT_GE(node_->counters().checkpoints, 5u);
  EXPECT_EQ(node_->counters().checkpoint_failures, 0u);

  const std::vector<char> sync_bytes = read_all((dir_.path() / "sync.trvs").string());
  ASSERT_GT(sync_bytes.size(), rcs::kSavedHeaderSize + route::kRouteMetaSize);
  EXPECT_TRUE(sync_bytes == read_all((dir_.path() / "bg.trvs").string()));
  EXPECT_EQ(bg_plans, sync_plans) << "every waypoint list published, up to the save, the same";
}

TEST_F(PlannerLockstep, ARouteSaveFailureThroughTheSaverIsReportedInALaterCycle) {
  wall(0, kN - 1);
  rcs::BackgroundSaver saver;
  make_node(PlannerNodeConfig{}, &saver, "no_such_dir/route.trvs");
  std::string error;
  ASSERT_TRUE(saver.start(error)) << error;
  start();
  drive_to(cx(105), cy(100));
  command(msg::kSaveRoute);
  cycle();
  EXPECT_EQ(node_->last_status().state, rcs::NodeState::kExec);
  ASSERT_TRUE(saver.flush(kFlushWait));
  cycle();
  EXPECT_EQ(node_->last_status().state, rcs::NodeState::kError);
  EXPECT_EQ(node_->last_status().error_code,
            static_cast<std::uint32_t>(msg::PlannerError::kSaveFailed));
  EXPECT_EQ(node_->counters().save_failures, 1u);
  EXPECT_EQ(status_u32(node_->last_status(), 36), 1u);
  EXPECT_NE(std::string(node_->last_save().what()).find("no_such_dir"), std::string::npos);
  // Planning goes on.
  const std::uint64_t plans = node_->counters().plans;
  wall(0, kN - 1);
  cycle();
  EXPECT_GT(node_->counters().plans, plans);
}

// A checkpoint written mid-run loads back and holds the route as recorded when it was taken (not
// cleaned: the state to resume recording from), not the points recorded after it; the route file
// itself stays the goal's.
TEST_F(PlannerLockstep, ACheckpointHoldsTheRecordedRouteAtItsTime) {
  wall(0, kN - 1);
  rcs::BackgroundSaver saver;
  PlannerNodeConfig config;
  config.checkpoint_period_s = 2.0;
  make_node(config, &saver);
  std::string error;
  ASSERT_TRUE(saver.start(error)) << error;
  start();
  const rcs::SaverSlot checkpoint_slot{1};  // the node's second slot
  route::Route at_last_checkpoint;
  std::uint64_t seen = 0;
  const auto watch = [&] {
    // The cycle that queued a checkpoint: what it was taken from.
    if (saver.counters(checkpoint_slot).queued != seen) {
      seen = saver.counters(checkpoint_slot).queued;
      at_last_checkpoint = node_->recorder().route();
    }
    EXPECT_TRUE(saver.flush(kFlushWait));  // as in real time, where a cycle outlasts the write
  };
  drive_loop(watch);
  // On east until the next checkpoint, then 1.6 s more (the period is 2 s): 3.2 m not in it.
  const std::uint64_t before = seen;
  while (seen == before) {
    ASSERT_LT(east_, cx(100) + 40.0);
    drive_to(east_ + 0.2, north_, watch);
  }
  for (int i = 0; i < 16; ++i)
    drive_to(east_ + 0.2, north_, watch);
  ASSERT_EQ(seen, before + 1);
  ASSERT_GE(seen, 3u);
  const route::Route& now = node_->recorder().route();
  ASSERT_GT(now.points.size(), at_last_checkpoint.points.size() + 2)
      << "points were recorded after the last checkpoint";
  route::RouteMemory memory;
  route::Route back;
  const rcs::SavedResult loaded =
      memory.load((dir_.path() / "route.trvs.checkpoint").string(), 17, true, back);
  ASSERT_TRUE(loaded.ok()) << loaded.what();
  ASSERT_EQ(back.points.size(), at_last_checkpoint.points.size());
  for (std::size_t i = 0; i < back.points.size(); ++i) {
    EXPECT_EQ(back.points[i].x, at_last_checkpoint.points[i].x) << i;
    EXPECT_EQ(back.points[i].y, at_last_checkpoint.points[i].y) << i;
  }
  EXPECT_FALSE(std::filesystem::exists(dir_.path() / "route.trvs"));
  cycle();
  EXPECT_EQ(node_->counters().checkpoints, seen) << node_->last_checkpoint().what();
  EXPECT_EQ(status_u32(node_->last_status(), 40), seen);
}

TEST_F(PlannerLockstep, NoAllocationsPerCycleWithTheSaverAndCheckpoints) {
  wall(140, 142);
  rcs::BackgroundSaver saver;
  PlannerNodeConfig config;
  config.checkpoint_period_s = 0.1;  // every cycle
  make_node(config, &saver);
  std::string error;
  ASSERT_TRUE(saver.start(error)) << error;
  start();
  int i = 0;
  const std::uint64_t allocations = traverse::test::allocations_in_steady_state(5, 40, [&] {
    if (++i % 2 == 0)
      publish_grid();
    if (i % 10 == 0)
      command(msg::kSaveRoute);
    east_ += 0.3;
    cycle();
    EXPECT_TRUE(saver.flush(kFlushWait));
  });
  EXPECT_EQ(allocations, 0u);
  EXPECT_GE(node_->counters().checkpoints, 30u);
  EXPECT_GE(node_->counters().routes_saved, 4u);
  EXPECT_EQ(node_->counters().save_failures, 0u);
}

}  // namespace
}  // namespace traverse::planning::nodes
