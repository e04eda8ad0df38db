// The BG2 waypoint generator and A* planner node (paper section 5; DESIGN.md sections 1 and 7: 5 Hz
// or on map change): WM2's enumerated 201x201 grid becomes step multipliers through the cost table
// (heading bias, and lower costs near the remembered route as guidance), A* plans from the vehicle
// cell to the goal cell (when no path avoids every blocked cell, and unblock_if_no_path is set,
// once more with only lethal cells blocked), the path is pulled taut against the same multipliers
// (path.taut; planning/astar/taut_path.hpp) so it heads at any angle, the waypoint generator keeps
// the plan or the route, whichever is cheaper, and publishes it in local coordinates. It also
// records the driven route and, on kSaveRoute, cleans and saves it for the next run. With a
// background saver (use_saver; the board always gives one) the save and the periodic checkpoints of
// the recorded route only encode the route into the saver's buffer in the cycle and are reported in
// a later cycle; without one (tests, tools) kSaveRoute writes the file in the cycle. See
// docs/bg-nodes.md and docs/route-memory.md. Start-up (constructor, configure, load_route,
// use_saver) may allocate; run_cycle does not.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>

#include "firmware_like/msg/command_verbs.hpp"
#include "firmware_like/msg/map_messages.hpp"
#include "firmware_like/msg/plan_messages.hpp"
#include "firmware_like/msg/pose_messages.hpp"
#include "firmware_like/rcs/background_saver.hpp"
#include "firmware_like/rcs/channel.hpp"
#include "firmware_like/rcs/node.hpp"
#include "firmware_like/rcs/save_job.hpp"
#include "firmware_like/rcs/saved_file.hpp"
#include "planning/astar/grid_astar.hpp"
#include "planning/astar/taut_path.hpp"
#include "planning/cost_table/cost_table.hpp"
#include "planning/route/route.hpp"
#include "planning/route/route_clean.hpp"
#include "planning/route/route_memory.hpp"
#include "planning/waypoints/replan_policy.hpp"
#include "planning/waypoints/waypoint_generator.hpp"

namespace traverse::planning::nodes {

constexpr int kPlannerCells = msg::kPlannerGridSize * msg::kPlannerGridSize;
using PlannerSearch = astar::GridAStar<msg::kPlannerGridSize, msg::kPlannerGridSize>;

struct PlannerNodeConfig {
  cost_table::CostTableConfig cost_table;
  waypoints::WaypointConfig waypoints;
  waypoints::ReplanConfig replan;
  // Route guidance: a passable cell within route_radius_m of the remembered route has its
  // multiplier scaled by route_scale on the route, rising linearly to 1 at the radius.
  double route_radius_m = 2.0;
  float route_scale = 0.6f;  // (0, 1]; 1 turns guidance off
  route::CleanParams clean;
  std::string route_file;  // where kSaveRoute writes; empty: saving is refused
  // With a saver, the recorded route (as recorded, not cleaned: the state to resume from) goes to
  // route_file + ".checkpoint" this often while running; 0: never. The board sets it from
  // config/world_model.toml's memory.checkpoint_period_s, where it is defined for WM2 and BG2.
  double checkpoint_period_s = 0.0;
  // A goal cell that is blocked is replaced by the nearest passable cell within this many cells.
  int goal_search_radius_cells = 5;
};

// What the last plan did, for status and tests.
enum class PlanOutcome : std::uint8_t {
  kNone = 0,
  kPlanned = 1,      // A* found a path (the generator may still have chosen the route)
  kRouteOnly = 2,    // A* found none; the remembered route was used
  kNoPath = 3,       // neither: an empty waypoint list was published (BG1 stops)
  kOutsideGrid = 4,  // the vehicle is not on the planner grid: nothing published
  kNoGoal = 5,
  kZoneMismatch = 6,  // the grid or pose is in another UTM zone than the goal
};
const char* to_string(PlanOutcome outcome);

struct PlannerCounters {
  std::uint64_t plans = 0;  // waypoint lists published
  std::uint32_t astar_failures = 0;
  std::uint32_t goals_received = 0;
  std::uint32_t routes_saved = 0;
  std::uint32_t save_failures = 0;
  std::uint32_t checkpoints = 0;          // written
  std::uint32_t checkpoint_failures = 0;  // the write failed
  std::uint32_t checkpoints_skipped = 0;  // the last one was still being written
  std::uint32_t goal_clipped = 0;         // plans whose goal was outside the grid
  std::uint32_t unblocked_plans = 0;      // paths found only with just the lethal cells blocked
  std::uint64_t taut_cells_removed = 0;   // grid path cells the taut pass replaced by segments
};

class PlannerNode : public rcs::Node {
 public:
  explicit PlannerNode(const PlannerNodeConfig& config = {});
  ~PlannerNode() override;  // out of line: the search and buffers are built and freed in one place

  void bind(rcs::ChannelReader<msg::PlannerGrid> grid, rcs::ChannelReader<msg::GlobalPose> pose,
            rcs::ChannelWriter<msg::WaypointList> waypoints) {
    grid_in_ = grid;
    pose_in_ = pose;
    waypoints_out_ = waypoints;
  }

  // Start-up: the goal as the supervisor would command it (the command kSetGoal does the same).
  bool set_goal(const msg::GoalArgs& goal);
  // Start-up: loads the remembered route of the goal's zone. A missing or damaged file is
  // reported in the result and ignored (the run explores as on a first run).
  rcs::SavedResult load_route(const std::string& path, int utm_zone, bool north);
  // Start-up, before saver.start(): saves and checkpoints go through `saver` (two slots of the
  // route's largest payload). False when the saver has no slot left.
  bool use_saver(rcs::BackgroundSaver& saver);

  const route::Route& remembered_route() const { return remembered_; }
  const route::RouteRecorder& recorder() const { return recorder_; }
  const waypoints::WaypointResult& last_result() const { return buffers_->result; }
  const msg::WaypointList& last_published() const { return buffers_->message; }
  PlanOutcome last_outcome() const { return outcome_; }
  astar::PlanResult last_search() const { return search_result_; }
  // Of the last plan's taut pass (points = the corners published; zero when it was off).
  astar::TautResult last_taut() const { return taut_result_; }
  astar::GridCell last_goal_cell() const { return goal_cell_; }
  waypoints::ReplanReason last_reason() const { return reason_; }
  const PlannerCounters& counters() const { return counters_; }
  // Of the last commanded save (with a saver: once the thread has written it).
  const rcs::SavedResult& last_save() const { return buffers_->save.result(); }
  // Of the last checkpoint written, at route_file + ".checkpoint".
  const rcs::SavedResult& last_checkpoint() const { return buffers_->checkpoint.result(); }
  bool save_in_flight() const { return buffers_->save.in_flight(); }
  route::CleanStats last_clean() const { return clean_stats_; }
  bool on_local_pose() const { return hold_transform_; }

 protected:
  rcs::NodeState on_command(const rcs::NodeCommand& command) override;
  void always(const rcs::CycleContext& context) override;
  rcs::NodeState execute(const rcs::CycleContext&) override;
  void fill_module_status(std::uint8_t (&bytes)[rcs::kModuleStatusBytes]) override;

 private:
  void plan(rcs::Nanos now);
  // Step multipliers from `table` into the buffers (with the route guidance when `guided`: the
  // route's distance raster is already in them), then A* from `start` to the goal cell: sets
  // search_result_, goal_cell_ and the path cells.
  void search(const cost_table::CostTable& table, const mapping::CostGridView& view,
              astar::GridCell start, bool guided);
  bool choose_goal_cell(const mapping::CostGridView& view, astar::GridCell vehicle,
                        astar::GridCell& out);
  rcs::NodeState save_route();
  // The saver's encoders: the cleaned route (buffers_->to_save) for the commanded save, the route
  // as recorded for the checkpoint.
  std::size_t encode_save(std::span<std::byte> buffer);
  std::size_t encode_checkpoint(std::span<std::byte> buffer);
  void count_saves(const rcs::SaveTally& tally);
  void count_checkpoints(const rcs::SaveTally& tally);
  void checkpoint(rcs::Nanos now);

  // Everything large, allocated once by the constructor.
  struct Buffers {
    msg::PlannerGrid grid;
    std::array<float, kPlannerCells> factors{};
    std::array<std::uint8_t, kPlannerCells> route_distance{};
    std::array<astar::GridCell, kPlannerCells> cells{};
    std::array<mapping::Point2d, kPlannerCells> path{};
    waypoints::WaypointResult result;
    msg::WaypointList message;
    route::Route to_save;
    route::RouteMemory memory;
    rcs::CommandedSave save;       // attached by use_saver; its result also the synchronous save's
    rcs::PeriodicSave checkpoint;  // to route_file + ".checkpoint"
  };

  PlannerNodeConfig config_;
  cost_table::CostTable table_;
  cost_table::CostTable unblocked_table_;
  waypoints::WaypointGenerator generator_;
  waypoints::ReplanPolicy policy_;
  astar::TautPath taut_;
  std::unique_ptr<PlannerSearch> search_;
  std::unique_ptr<Buffers> buffers_;
  std::array<char, rcs::kSavedMaxPath> route_file_{};
  route::Route remembered_;
  route::RouteRecorder recorder_;

  rcs::ChannelReader<msg::PlannerGrid> grid_in_;
  rcs::ChannelReader<msg::GlobalPose> pose_in_;
  rcs::ChannelWriter<msg::WaypointList> waypoints_out_;

  bool running_ = false;
  bool have_grid_ = false;
  bool have_pose_ = false;
  bool have_goal_ = false;
  bool hold_transform_ = false;
  msg::GoalArgs goal_;
  msg::GlobalPose pose_;
  mapping::FrameTransform transform_;
  std::uint64_t generation_ = 0;
  PlanOutcome outcome_ = PlanOutcome::kNone;
  astar::PlanResult search_result_;
  astar::TautResult taut_result_;
  astar::GridCell goal_cell_;
  waypoints::ReplanReason reason_ = waypoints::ReplanReason::kNone;
  route::CleanStats clean_stats_;
  PlannerCounters counters_;
};

}  // namespace traverse::planning::nodes
