#include "planning/bg2_planner/planner_node.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <span>

#include "planning/route/route_raster.hpp"

namespace traverse::planning::nodes {

namespace {

constexpr int kSize = msg::kPlannerGridSize;

mapping::CostGridView view_of(const msg::PlannerGrid& grid) {
  return mapping::CostGridView{grid.cells,       kSize,           kSize,
                               grid.cell_size_m, grid.origin_x_m, grid.origin_y_m};
}

// The cost table of the plan when no path avoids every blocked cell: only lethal cells blocked.
cost_table::CostTableConfig unblocked(cost_table::CostTableConfig config) {
  config.blocked_cost = mapping::kCostMaxTraversable + 1;
  return config;
}

std::size_t index_of(astar::GridCell c) {
  return static_cast<std::size_t>(c.y) * kSize + static_cast<std::size_t>(c.x);
}

}  // namespace

const char* to_string(PlanOutcome outcome) {
  switch (outcome) {
    case PlanOutcome::kNone:
      return "none";
    case PlanOutcome::kPlanned:
      return "planned";
    case PlanOutcome::kRouteOnly:
      return "route only";
    case PlanOutcome::kNoPath:
      return "no path";
    case PlanOutcome::kOutsideGrid:
      return "vehicle outside the grid";
    case PlanOutcome::kNoGoal:
      return "no goal";
    case PlanOutcome::kZoneMismatch:
      return "zone mismatch";
  }
  return "?";
}

PlannerNode::PlannerNode(const PlannerNodeConfig& config)
    : Node("planner"),
      config_(config),
      table_(config.cost_table),
      unblocked_table_(unblocked(config.cost_table)),
      generator_(config.waypoints),
      policy_(config.replan),
      search_(std::make_unique<PlannerSearch>()),
      buffers_(std::make_unique<Buffers>()) {
  const std::size_t n = std::min(config.route_file.size(), route_file_.size() - 1);
  std::memcpy(route_file_.data(), config.route_file.data(), n);
  route_file_[n] = '\0';
}

PlannerNode::~PlannerNode() = default;

bool PlannerNode::set_goal(const msg::GoalArgs& goal) {
  if (goal.utm_zone < 1 || goal.utm_zone > 60 || !std::isfinite(goal.easting_m) ||
      !std::isfinite(goal.northing_m))
    return false;
  goal_ = goal;
  have_goal_ = true;
  ++counters_.goals_received;
  policy_ = waypoints::ReplanPolicy(config_.replan);  // a new goal is planned at once
  return true;
}

rcs::SavedResult PlannerNode::load_route(const std::string& path, int utm_zone, bool north) {
  return buffers_->memory.load(path, utm_zone, north, remembered_);
}

bool PlannerNode::use_saver(rcs::BackgroundSaver& saver) {
  Buffers& b = *buffers_;
  if (!b.save.attach(saver, "route", route::kRouteMaxPayload, route_file_.data(),
                     rcs::SavedKind::kRoute, route::kRoutePayloadVersion,
                     rcs::SaveEncoder::of<&PlannerNode::encode_save>(this)) ||
      !b.checkpoint.attach(saver, "route checkpoint", route::kRouteMaxPayload,
                           rcs::checkpoint_path_for(config_.route_file), rcs::SavedKind::kRoute,
                           route::kRoutePayloadVersion, config_.checkpoint_period_s,
                           rcs::SaveEncoder::of<&PlannerNode::encode_checkpoint>(this))) {
    b.save = rcs::CommandedSave{};  // both or neither: without them, saves are synchronous
    return false;
  }
  return true;
}

rcs::NodeState PlannerNode::on_command(const rcs::NodeCommand& command) {
  // A save still in flight is counted when it finishes, but the state is the new command's.
  buffers_->save.new_command();
  switch (command.verb) {
    case rcs::CommandVerb::kStart:
      running_ = true;
      return rcs::NodeState::kExec;
    case rcs::CommandVerb::kStop:
      running_ = false;
      return rcs::NodeState::kDone;
    case rcs::CommandVerb::kInit:
      return rcs::NodeState::kDone;
    default:
      break;
  }
  // Module verbs complete at once and leave planning running (as the WM verbs do).
  if (command.verb == msg::kSetGoal) {
    if (set_goal(msg::goal_of(command)))
      return rcs::NodeState::kDone;
    set_error_code(static_cast<std::uint32_t>(msg::PlannerError::kBadGoal));
    return rcs::NodeState::kError;
  }
  if (command.verb == msg::kSaveRoute)
    return save_route();
  if (command.verb == msg::kUseLocalPose || command.verb == msg::kUseGlobalPose) {
    hold_transform_ = command.verb == msg::kUseLocalPose;
    return rcs::NodeState::kDone;
  }
  set_error_code(static_cast<std::uint32_t>(msg::PlannerError::kNotSupported));
  return rcs::NodeState::kError;
}

void PlannerNode::always(const rcs::CycleContext& context) {
  count_saves(buffers_->save.poll());
  count_checkpoints(buffers_->checkpoint.poll());
  msg::GlobalPose pose;
  if (pose_in_.read(pose).is_new() && pose.valid != 0) {
    pose_ = pose;
    have_pose_ = true;
    if (!hold_transform_) {
      transform_ = mapping::FrameTransform{pose.transform_x_m, pose.transform_y_m,
                                           pose.transform_yaw_rad, pose.utm_zone, pose.north != 0};
    }
    if (running_ && pose.utm_zone != 0) {
      if (recorder_.route().utm_zone == 0)
        recorder_.start(pose.utm_zone, pose.north != 0);
      recorder_.record({pose.easting_m, pose.northing_m});
      checkpoint(context.now);
    }
  }
  if (grid_in_.read(buffers_->grid).is_new())
    have_grid_ = true;
  if (!running_ || !have_grid_ || !have_pose_)
    return;
  if (!have_goal_) {
    outcome_ = PlanOutcome::kNoGoal;
    return;
  }
  const waypoints::WaypointList& current = buffers_->result.global;
  reason_ =
      policy_.check(context.now, buffers_->grid.generation, {pose_.easting_m, pose_.northing_m},
                    std::span<const mapping::Point2d>(current.data(), current.size()));
  if (!waypoints::ReplanPolicy::should_plan(reason_))
    return;
  plan(context.now);
  policy_.planned(context.now, buffers_->grid.generation);
}

bool PlannerNode::choose_goal_cell(const mapping::CostGridView& view, astar::GridCell vehicle,
                                   astar::GridCell& out) {
  const float* factors = buffers_->factors.data();
  astar::GridCell target{view.col_of(goal_.easting_m), view.row_of(goal_.northing_m)};
  if (!view.contains(target.x, target.y)) {
    // The goal is beyond the map: aim at the border cell where the straight line from the vehicle
    // to the goal leaves the grid.
    ++counters_.goal_clipped;
    const double vx = view.center_x(vehicle.x), vy = view.center_y(vehicle.y);
    const double dx = goal_.easting_m - vx, dy = goal_.northing_m - vy;
    const double x0 = view.origin_x, x1 = view.origin_x + kSize * view.cell_size_m;
    const double y0 = view.origin_y, y1 = view.origin_y + kSize * view.cell_size_m;
    double t = 1.0;
    if (dx > 0)
      t = std::min(t, (x1 - vx) / dx);
    if (dx < 0)
      t = std::min(t, (x0 - vx) / dx);
    if (dy > 0)
      t = std::min(t, (y1 - vy) / dy);
    if (dy < 0)
      t = std::min(t, (y0 - vy) / dy);
    target.x = std::clamp(view.col_of(vx + t * dx), 0, kSize - 1);
    target.y = std::clamp(view.row_of(vy + t * dy), 0, kSize - 1);
  }
  if (astar::is_passable(factors[index_of(target)])) {
    out = target;
    return true;
  }
  // Blocked: the nearest passable cell within the search radius (the follower and the next plan
  // sort out the last metres).
  const int r = config_.goal_search_radius_cells;
  int best = -1;
  for (int dy = -r; dy <= r; ++dy) {
    for (int dx = -r; dx <= r; ++dx) {
      const astar::GridCell c{target.x + dx, target.y + dy};
      if (!view.contains(c.x, c.y) || !astar::is_passable(factors[index_of(c)]))
        continue;
      const int d = dx * dx + dy * dy;
      if (best < 0 || d < best) {
        best = d;
        out = c;
      }
    }
  }
  return best >= 0;
}

void PlannerNode::plan(rcs::Nanos now) {
  Buffers& b = *buffers_;
  const msg::PlannerGrid& grid = b.grid;
  const mapping::CostGridView view = view_of(grid);
  if ((grid.utm_zone != 0 &&
       (grid.utm_zone != goal_.utm_zone || (grid.north != 0) != goal_.north)) ||
      (pose_.utm_zone != 0 &&
       (pose_.utm_zone != goal_.utm_zone || (pose_.north != 0) != goal_.north))) {
    outcome_ = PlanOutcome::kZoneMismatch;
    return;
  }
  const mapping::Point2d vehicle{pose_.easting_m, pose_.northing_m};
  const astar::GridCell start{view.col_of(vehicle.x), view.row_of(vehicle.y)};
  if (!view.contains(start.x, start.y)) {
    outcome_ = PlanOutcome::kOutsideGrid;
    return;
  }

  std::size_t path_points = 0;
  const bool goal_in_grid =
      view.contains(view.col_of(goal_.easting_m), view.row_of(goal_.northing_m));
  // The route's distance raster depends on the route and the grid only: made once per plan,
  // also when the search runs a second time.
  const route::RoutePoints& remembered = remembered_.points;
  const bool guided =
      !remembered.empty() && config_.route_scale < 1.0f &&
      route::rasterise_route(
          std::span<const mapping::Point2d>(remembered.data(), remembered.size()),
          route::RouteGridWindow{kSize, kSize, grid.cell_size_m, grid.origin_x_m, grid.origin_y_m},
          config_.route_radius_m,
          std::span<std::uint8_t>(b.route_distance.data(), b.route_distance.size()));
  search(table_, view, start, guided);
  if (search_result_.status != astar::PlanStatus::kFound && config_.cost_table.unblock_if_no_path) {
    search(unblocked_table_, view, start, guided);
    if (search_result_.status == astar::PlanStatus::kFound)
      ++counters_.unblocked_plans;
  }
  taut_result_ = astar::TautResult{};
  if (search_result_.status == astar::PlanStatus::kFound) {
    path_points = search_result_.path_cells;
    if (config_.cost_table.taut_path) {
      // Against the multipliers this path was found on (the second table's when it was unblocked):
      // a shortcut never costs more than the cells it replaces, on the search's own terms.
      taut_result_ = taut_.pull(astar::StepCosts{b.factors.data(), kSize, kSize, 0.0f},
                                std::span<astar::GridCell>(b.cells.data(), path_points));
      counters_.taut_cells_removed += path_points - taut_result_.points;
      path_points = taut_result_.points;
    }
    for (std::size_t i = 0; i < path_points; ++i)
      b.path[i] = {view.center_x(b.cells[i].x), view.center_y(b.cells[i].y)};
    // The last waypoint is the goal itself when it lies in the goal cell.
    if (goal_in_grid &&
        goal_cell_ == astar::GridCell{view.col_of(goal_.easting_m), view.row_of(goal_.northing_m)})
      b.path[path_points - 1] = {goal_.easting_m, goal_.northing_m};
  } else {
    ++counters_.astar_failures;
  }

  generator_.generate(view, std::span<const mapping::Point2d>(b.path.data(), path_points),
                      std::span<const mapping::Point2d>(remembered.data(), remembered.size()),
                      vehicle, transform_, b.result);
  const waypoints::WaypointResult& r = b.result;
  if (r.source == waypoints::PathSource::kNone)
    outcome_ = PlanOutcome::kNoPath;
  else
    outcome_ = path_points > 0 ? PlanOutcome::kPlanned : PlanOutcome::kRouteOnly;

  msg::WaypointList& m = b.message;
  m.stamp_ns = now;
  m.generation = ++generation_;
  const mapping::Point2d goal_local =
      transform_.to_local(mapping::Point2d{goal_.easting_m, goal_.northing_m});
  m.goal_x_m = static_cast<float>(goal_local.x);
  m.goal_y_m = static_cast<float>(goal_local.y);
  m.source = static_cast<msg::PathSource>(r.source);
  m.path_cost = static_cast<float>(r.source == waypoints::PathSource::kRoute ? r.route_cost.cost
                                                                             : r.planner_cost.cost);
  const std::size_t count = std::min(r.local.size(), msg::kWaypointCapacity);
  m.count = static_cast<std::uint16_t>(count);
  for (std::size_t i = 0; i < count; ++i)
    m.points[i] = {static_cast<float>(r.local[i].x), static_cast<float>(r.local[i].y)};
  waypoints_out_.write(m);
  ++counters_.plans;
}

void PlannerNode::search(const cost_table::CostTable& table, const mapping::CostGridView& view,
                         astar::GridCell start, bool guided) {
  Buffers& b = *buffers_;
  const std::span<float> factors(b.factors.data(), b.factors.size());
  table.build(view, cost_table::VehicleCell{start.x, start.y, pose_.yaw_rad}, factors);
  float min_factor = table.min_factor();
  if (guided) {
    // Guidance, not a rail: only passable cells get cheaper, and never below route_scale.
    const double radius = config_.route_radius_m;
    const double scale = config_.route_scale;
    for (std::size_t i = 0; i < b.factors.size(); ++i) {
      const std::uint8_t d = b.route_distance[i];
      if (d == route::kRouteFar || !astar::is_passable(b.factors[i]))
        continue;
      const double f = std::min(1.0, d * route::kRouteDistanceUnit / radius);
      b.factors[i] = static_cast<float>(b.factors[i] * (scale + (1.0 - scale) * f));
    }
    min_factor *= config_.route_scale;
  }
  // The vehicle is already in its cell: a lethal mark there (a bumper hit) must not stop the plan.
  if (!astar::is_passable(b.factors[index_of(start)]))
    b.factors[index_of(start)] = table.escape_factor();

  search_result_ = astar::PlanResult{};
  if (choose_goal_cell(view, start, goal_cell_)) {
    search_result_ =
        search_->search(astar::StepCosts{b.factors.data(), kSize, kSize, min_factor}, start,
                        goal_cell_, std::span<astar::GridCell>(b.cells.data(), b.cells.size()));
  } else {
    search_result_.status = astar::PlanStatus::kGoalBlocked;
  }
}

rcs::NodeState PlannerNode::save_route() {
  const auto fail = [this](msg::PlannerError e) {
    set_error_code(static_cast<std::uint32_t>(e));
    ++counters_.save_failures;
    return rcs::NodeState::kError;
  };
  if (route_file_[0] == '\0')
    return fail(msg::PlannerError::kNoRouteFile);
  if (recorder_.full())
    return fail(msg::PlannerError::kRouteFull);
  if (have_pose_ && !recorder_.route().points.empty()) {
    const mapping::Point2d last = recorder_.route().points.back();
    if (std::hypot(pose_.easting_m - last.x, pose_.northing_m - last.y) > 0.05)
      recorder_.record_final({pose_.easting_m, pose_.northing_m});
  }
  if (recorder_.route().points.size() < 2)
    return fail(msg::PlannerError::kNothingToSave);
  Buffers& b = *buffers_;
  b.to_save = recorder_.route();
  clean_stats_ = route::clean_route(b.to_save.points, config_.clean);
  if (b.save.attached()) {
    count_saves(b.save.command());
    return rcs::NodeState::kExec;
  }
  b.save.result() = b.memory.save(route_file_.data(), b.to_save);
  if (!b.save.result().ok())
    return fail(msg::PlannerError::kSaveFailed);
  ++counters_.routes_saved;
  return rcs::NodeState::kDone;
}

// The route has a zone (it has points) and fits (kRouteMaxPayload): encoding cannot fail.
std::size_t PlannerNode::encode_save(std::span<std::byte> buffer) {
  return route::encode_route(buffers_->to_save, buffer);
}

// The route as recorded so far (the goal's save cleans it; a checkpoint is the state to resume
// recording from).
std::size_t PlannerNode::encode_checkpoint(std::span<std::byte> buffer) {
  return route::encode_route(recorder_.route(), buffer);
}

void PlannerNode::count_saves(const rcs::SaveTally& tally) {
  counters_.routes_saved += tally.written;
  counters_.save_failures += tally.failed;
  if (tally.command_failed)
    set_error_code(static_cast<std::uint32_t>(msg::PlannerError::kSaveFailed));
}

void PlannerNode::count_checkpoints(const rcs::SaveTally& tally) {
  counters_.checkpoints += tally.written;
  counters_.checkpoint_failures += tally.failed;
  counters_.checkpoints_skipped += tally.skipped;
}

// A route of fewer than two points is no checkpoint yet: it is tried again at the next pose.
void PlannerNode::checkpoint(rcs::Nanos now) {
  if (buffers_->checkpoint.due(now) && recorder_.route().points.size() >= 2)
    count_checkpoints(buffers_->checkpoint.submit(now));
}

rcs::NodeState PlannerNode::execute(const rcs::CycleContext&) {
  return buffers_->save.take_state();
}

void PlannerNode::fill_module_status(std::uint8_t (&bytes)[rcs::kModuleStatusBytes]) {
  // Layout: outcome, source, replan reason, flags (1 running, 2 goal, 4 on local pose, 8 route
  // loaded), A* status, then little-endian as in memory: generation (u64 at 8), expansions (u32 at
  // 16), recorded route points (u32 at 20), remembered route points (u32 at 24), path cost (f32 at
  // 28).
  std::memset(bytes, 0, sizeof bytes);
  bytes[0] = static_cast<std::uint8_t>(outcome_);
  bytes[1] = static_cast<std::uint8_t>(buffers_->message.source);
  bytes[2] = static_cast<std::uint8_t>(reason_);
  bytes[3] =
      static_cast<std::uint8_t>((running_ ? 1 : 0) | (have_goal_ ? 2 : 0) |
                                (hold_transform_ ? 4 : 0) | (remembered_.points.empty() ? 0 : 8));
  bytes[4] = static_cast<std::uint8_t>(search_result_.status);
  std::memcpy(bytes + 8, &generation_, sizeof generation_);
  const std::uint32_t words[3] = {search_result_.expansions,
                                  static_cast<std::uint32_t>(recorder_.route().points.size()),
                                  static_cast<std::uint32_t>(remembered_.points.size())};
  std::memcpy(bytes + 16, words, sizeof words);
  std::memcpy(bytes + 28, &buffers_->message.path_cost, sizeof(float));
  // Saving (u32 from 32): routes saved, save failures, checkpoints written, checkpoints failed or
  // skipped.
  const std::uint32_t saving[4] = {counters_.routes_saved, counters_.save_failures,
                                   counters_.checkpoints,
                                   counters_.checkpoint_failures + counters_.checkpoints_skipped};
  std::memcpy(bytes + 32, saving, sizeof saving);
}

}  // namespace traverse::planning::nodes
