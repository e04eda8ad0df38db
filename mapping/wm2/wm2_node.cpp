#include "mapping/wm2/wm2_node.hpp"

#include <cmath>
#include <cstring>
#include <memory>
#include <span>

#include "mapping/world_model/batch_insert.hpp"
#include "mapping/world_model/wm_status.hpp"

namespace traverse::mapping::wm {

namespace {

std::uint8_t strongest_confidence(const cells::MapCell& cell) {
  std::uint8_t best = 0;
  for (const cells::SourceEvidence& e : cell.sources)
    best = e.confidence > best ? e.confidence : best;
  return best;
}

bool pose_usable(const msg::GlobalPose& p) {
  return p.valid != 0 && p.utm_zone >= 1 && p.utm_zone <= 60 && std::isfinite(p.easting_m) &&
         std::isfinite(p.northing_m) && std::isfinite(p.yaw_rad) &&
         std::isfinite(p.transform_x_m) && std::isfinite(p.transform_y_m) &&
         std::isfinite(p.transform_yaw_rad);
}

}  // namespace

void MemoryFiller::fill(int world_col, int world_row, cells::MapCell& cell) {
  const memory::RememberedCell r = memory_.lookup(world_col, world_row);
  if (r.confidence == 0 || !(is_traversable(r.cost) || r.cost == kCostLethal))
    return;
  const double scaled = std::round(r.confidence * scale_);
  const double max = fusion_.max_confidence;
  const auto confidence =
      static_cast<std::uint8_t>(scaled < 1.0 ? 1.0 : (scaled > max ? max : scaled));
  if (r.cost == kCostLethal)
    cell.evidence(cells::Source::kContact) = {kCostLethal, confidence};
  else
    cell.evidence(cells::Source::kTerrainLearning) = {r.cost, confidence};
  cell.fused = cells::fuse_cell(cell, fusion_);
  ++filled_;
}

Wm2Node::Wm2Node(const WmCommonConfig& config, const Wm2Config& memory_config,
                 const cells::FusionParams& fusion)
    : Node("wm2"),
      config_(config),
      memory_config_(memory_config),
      fusion_(fusion),
      grid_(std::make_unique<Wm2Grid>(kWm2CellSize)),
      memory_(std::make_unique<memory::MapMemory>(memory::MapOrigin{})),
      filler_(*memory_, fusion_, memory_config.prior_confidence_scale),
      batch_(std::make_unique<msg::CostCellBatch>()),
      merge_(std::make_unique<CellMaxMerge>()),
      out_(std::make_unique<msg::PlannerGrid>()),
      raster_(std::make_unique<std::array<Cost, Wm2Grid::kCells>>()),
      load_(std::make_unique<rcs::SavedResult>()),
      remembered_load_(std::make_unique<rcs::SavedResult>()),
      loaded_(std::make_unique<memory::MapMemory>(memory::MapOrigin{})) {
  grid_->set_filler(&filler_);
  out_->cell_size_m = kWm2CellSize;
  std::memset(out_->cells, kCostUnknown, sizeof(out_->cells));
  load_remembered();
}

// Start-up: the files are read here, never in a cycle; place() then only copies memory. The
// remembered map first, the a priori map when there is none (or it was refused).
void Wm2Node::load_remembered() {
  if (!memory_config_.map_file.empty()) {
    *remembered_load_ = loaded_->load(memory_config_.map_file);
    *load_ = *remembered_load_;
    if (!remembered_load_->ok())
      ++counters_.load_failures;
  }
  if ((memory_config_.map_file.empty() || !remembered_load_->ok()) &&
      !memory_config_.a_priori_map.empty()) {
    *load_ = loaded_->load(memory_config_.a_priori_map);
    if (!load_->ok())
      ++counters_.load_failures;
  }
  have_loaded_ =
      (!memory_config_.map_file.empty() || !memory_config_.a_priori_map.empty()) && load_->ok();
}

void Wm2Node::bind(rcs::ChannelReader<msg::GlobalPose> pose,
                   rcs::ChannelWriter<msg::PlannerGrid> grid) {
  pose_in_ = pose;
  grid_out_ = grid;
}

bool Wm2Node::add_batch_input(rcs::ChannelReader<msg::CostCellBatch> batches) {
  if (input_count_ >= kMaxBatchInputs || !batches.valid())
    return false;
  inputs_[static_cast<std::size_t>(input_count_++)] = std::move(batches);
  return true;
}

bool Wm2Node::use_saver(rcs::BackgroundSaver& saver) {
  const std::string& file = memory_config_.map_file;
  if (!save_.attach(saver, "wm2 map", memory::kMapMemoryPayloadSize, file,
                    rcs::SavedKind::kMapMemory, memory::kMapMemoryPayloadVersion,
                    rcs::SaveEncoder::of<&Wm2Node::encode_save>(this)) ||
      !checkpoint_.attach(saver, "wm2 checkpoint", memory::kMapMemoryPayloadSize,
                          rcs::checkpoint_path_for(file), rcs::SavedKind::kMapMemory,
                          memory::kMapMemoryPayloadVersion, memory_config_.checkpoint_period_s,
                          rcs::SaveEncoder::of<&Wm2Node::encode_checkpoint>(this))) {
    save_ = rcs::CommandedSave{};  // both or neither: without them, saves are synchronous
    return false;
  }
  checkpoint_memory_ = std::make_unique<memory::MapMemory>(memory::MapOrigin{});
  return true;
}

// The first valid pose fixes the UTM zone: the memory is laid out around the vehicle (in place, no
// allocation), the remembered map (or the a priori one) replaces it when a file loads, and the
// whole window is filled from it.
// The remembered map keeps its own placement while the vehicle is well inside it (so that runs from
// one start share one raster); otherwise the raster is centred on the vehicle and takes the cells
// of the remembered one where they overlap. A remembered map that overlaps nothing around here is
// another place's: unused, reported, and never saved over (map_of_another_place()).
void Wm2Node::place(const msg::GlobalPose& pose) {
  const memory::MapOrigin here = memory::map_origin_centred_on(
      pose.utm_zone, pose.north != 0, kWm2CellSize, pose.easting_m, pose.northing_m);
  const std::int32_t col = memory::world_cell(pose.easting_m, kWm2CellSize);
  const std::int32_t row = memory::world_cell(pose.northing_m, kWm2CellSize);
  // Room for WM2's window (half of it either way) and a strip beyond, before a scroll leaves it.
  constexpr std::int32_t kPlacementMargin = kWm2Size / 2 + 50;
  if (have_loaded_ && loaded_->same_frame(here) &&
      loaded_->contains_with_margin(col, row, kPlacementMargin)) {
    *memory_ = *loaded_;
  } else {
    std::destroy_at(memory_.get());
    std::construct_at(memory_.get(), here);
    if (have_loaded_ && memory_->copy_overlap(*loaded_) == 0 && loaded_->known_cells() > 0) {
      const memory::MapOrigin& file = loaded_->origin();
      const double centre_e = file.easting() + 0.5 * memory::kMapMemoryCols * file.cell_size_m;
      const double centre_n = file.northing() + 0.5 * memory::kMapMemoryRows * file.cell_size_m;
      const std::string_view path =
          remembered_load_->ok() ? memory_config_.map_file : memory_config_.a_priori_map;
      load_->fail(rcs::SavedError::kBadPayload,
                  "%.*s: a map of another place (UTM zone %d%s, centre %.0f m E, %.0f m N; here "
                  "zone %d, %.0f m E, %.0f m N): not used, and left as it is on disk (this run's "
                  "map is not saved over it)",
                  static_cast<int>(path.size()), path.data(), file.utm_zone, file.north ? "N" : "S",
                  centre_e, centre_n, pose.utm_zone, pose.easting_m, pose.northing_m);
      map_of_another_place_ = true;
      ++counters_.load_failures;
    }
  }
  const std::uint64_t before = filler_.filled();
  grid_->reset(pose.easting_m, pose.northing_m);
  counters_.cells_filled += filler_.filled() - before;
  placed_ = true;
  dirty_ = true;
}

void Wm2Node::store_cell(int col, int row, const cells::MapCell& cell) {
  // Unknown cells keep whatever the memory knew: not seeing a cell is no evidence about it.
  if (cell.fused == kCostUnknown)
    return;
  if (memory_->store(col, row, cell.fused, strongest_confidence(cell)))
    ++counters_.cells_stored;
}

void Wm2Node::store_leaving(const CellRect& next) {
  grid_->for_each_cell(grid_->window(), [&](int col, int row, cells::MapCell& cell) {
    if (col < next.col0 || col >= next.col1 || row < next.row0 || row >= next.row1)
      store_cell(col, row, cell);
  });
}

rcs::NodeState Wm2Node::on_command(const rcs::NodeCommand& command) {
  // A save still in flight is counted when it finishes, but the state is the new command's.
  save_.new_command();
  if (rcs::NodeState state; rcs::running_verb(command, running_, state))
    return state;
  if (command.verb == msg::kSaveMap)
    return save_map();
  if (command.verb == msg::kClearMap) {
    memory_->clear();
    if (placed_)
      grid_->reset(pose_.easting_m, pose_.northing_m);
    dirty_ = true;
    return rcs::NodeState::kDone;
  }
  set_error_code(static_cast<std::uint32_t>(msg::WmError::kNotSupported));
  return rcs::NodeState::kError;
}

void Wm2Node::store_window(memory::MapMemory& into) {
  grid_->for_each_cell(grid_->window(), [&](int col, int row, cells::MapCell& cell) {
    if (&into == memory_.get()) {
      store_cell(col, row, cell);
    } else if (cell.fused != kCostUnknown) {
      into.store(col, row, cell.fused, strongest_confidence(cell));
    }
  });
}

rcs::NodeState Wm2Node::save_map() {
  if (memory_config_.map_file.empty()) {
    set_error_code(static_cast<std::uint32_t>(msg::WmError::kNoMapFile));
    return rcs::NodeState::kError;
  }
  if (!placed_) {
    set_error_code(static_cast<std::uint32_t>(msg::WmError::kNoPoseYet));
    return rcs::NodeState::kError;
  }
  if (map_of_another_place_) {
    ++counters_.saves_withheld;
    set_error_code(static_cast<std::uint32_t>(msg::WmError::kMapOfAnotherPlace));
    return rcs::NodeState::kError;
  }
  if (save_.attached()) {
    count_saves(save_.command());
    return rcs::NodeState::kExec;
  }
  store_window(*memory_);
  save_.result() = memory_->save(memory_config_.map_file);
  if (!save_.result().ok()) {
    ++counters_.save_failures;
    set_error_code(static_cast<std::uint32_t>(msg::WmError::kSaveFailed));
    return rcs::NodeState::kError;
  }
  ++counters_.saves;
  return rcs::NodeState::kDone;
}

// The window goes into the memory as the synchronous save does, so the file is the same bytes.
std::size_t Wm2Node::encode_save(std::span<std::byte> buffer) {
  store_window(*memory_);
  return memory_->encode(buffer);
}

// The memory as the goal's save would write it now; memory_ is not touched.
std::size_t Wm2Node::encode_checkpoint(std::span<std::byte> buffer) {
  *checkpoint_memory_ = *memory_;
  store_window(*checkpoint_memory_);
  return checkpoint_memory_->encode(buffer);
}

void Wm2Node::count_saves(const rcs::SaveTally& tally) {
  counters_.saves += tally.written;
  counters_.save_failures += tally.failed;
  if (tally.command_failed)
    set_error_code(static_cast<std::uint32_t>(msg::WmError::kSaveFailed));
}

void Wm2Node::count_checkpoints(const rcs::SaveTally& tally) {
  counters_.checkpoints += tally.written;
  counters_.checkpoint_failures += tally.failed;
  counters_.checkpoints_skipped += tally.skipped;
}

void Wm2Node::checkpoint(rcs::Nanos now) {
  if (map_of_another_place_)
    return;  // its checkpoint would be adopted over it after an unclean end
  if (checkpoint_.due(now))
    count_checkpoints(checkpoint_.submit(now));
}

rcs::NodeState Wm2Node::execute(const rcs::CycleContext&) {
  return save_.take_state();
}

void Wm2Node::always(const rcs::CycleContext& context) {
  count_saves(save_.poll());
  count_checkpoints(checkpoint_.poll());
  if (!running_)
    return;
  msg::GlobalPose pose;
  if (pose_in_.read(pose).is_new() && pose_usable(pose)) {
    pose_ = pose;
    have_pose_ = true;
    transform_ = FrameTransform{pose.transform_x_m, pose.transform_y_m, pose.transform_yaw_rad,
                                pose.utm_zone, pose.north != 0};
  }
  if (!have_pose_) {
    ++counters_.cycles_without_pose;
    for (int i = 0; i < input_count_; ++i) {
      for (int n = 0; n < config_.max_batches_per_input; ++n) {
        if (!inputs_[static_cast<std::size_t>(i)].read(*batch_).is_new())
          break;
        ++counters_.batches_without_pose;
      }
    }
    return;
  }
  if (!placed_)
    place(pose_);

  bool changed = dirty_;
  int vc = 0, vr = 0;
  if (grid_->world_cell_of(pose_.easting_m, pose_.northing_m, vc, vr)) {
    const CellRect next{vc - kWm2Size / 2, vr - kWm2Size / 2, vc - kWm2Size / 2 + kWm2Size,
                        vr - kWm2Size / 2 + kWm2Size};
    if (next.col0 != grid_->origin_col() || next.row0 != grid_->origin_row()) {
      store_leaving(next);
      const std::uint64_t before = filler_.filled();
      grid_->scroll_to_cell(vc, vr);
      counters_.cells_filled += filler_.filled() - before;
      changed = true;
    }
  }

  CellRect touched;
  const FrameTransform& t = transform_;
  const auto local_to_global = [&t](Point2d p) { return t.to_global(p); };
  const auto identity = [](Point2d p) { return p; };
  for (int i = 0; i < input_count_; ++i) {
    rcs::ChannelReader<msg::CostCellBatch>& input = inputs_[static_cast<std::size_t>(i)];
    for (int n = 0; n < config_.max_batches_per_input; ++n) {
      const rcs::ReadResult r = input.read(*batch_);
      counters_.batches_missed += r.missed;
      if (!r.is_new())
        break;
      BatchStats s;
      if (batch_->frame == msg::MapFrame::kLocal) {
        s = insert_batch<kWm2Size>(*grid_, *batch_, local_to_global, config_.height_obstacle_cost,
                                   fusion_, merge_.get());
      } else if (batch_->frame == msg::MapFrame::kGlobal) {
        s = insert_batch<kWm2Size>(*grid_, *batch_, identity, config_.height_obstacle_cost, fusion_,
                                   merge_.get());
      } else {
        ++counters_.batches_refused;
        continue;
      }
      ++counters_.batches;
      counters_.cells_inserted += static_cast<std::uint64_t>(s.cost_inserted);
      counters_.heights_inserted += static_cast<std::uint64_t>(s.height_inserted);
      counters_.cells_outside += static_cast<std::uint64_t>(s.outside);
      counters_.cells_rejected += static_cast<std::uint64_t>(s.rejected);
      merge_rect(touched, s.touched);
    }
  }
  if (footprint_gate_.should_vote(pose_.easting_m, pose_.northing_m, config_.footprint)) {
    const int voted = cells::drive_over(*grid_, config_.footprint, pose_.easting_m,
                                        pose_.northing_m, pose_.yaw_rad, fusion_);
    counters_.footprint_cells += static_cast<std::uint64_t>(voted);
    merge_rect(touched, footprint_rect(*grid_, config_.footprint, pose_.easting_m, pose_.northing_m,
                                       pose_.yaw_rad));
  }
  changed = fuse_changed(*grid_, touched, fusion_) || changed;
  publish(context.now, changed);
  checkpoint(context.now);
}

// The planner grid is WM2's window plus one row (north) and one column (east) beyond it, so that
// the vehicle's cell is its centre (100, 100); those cells lie outside WM2 and stay unknown.
void Wm2Node::publish(rcs::Nanos now, bool changed) {
  if (changed) {
    grid_->write_raster(std::span<Cost, Wm2Grid::kCells>(*raster_), cells::fused_cost);
    constexpr int kOut = msg::kPlannerGridSize;
    for (int r = 0; r < kWm2Size; ++r) {
      std::memcpy(out_->cells + static_cast<std::ptrdiff_t>(r) * kOut,
                  raster_->data() + static_cast<std::ptrdiff_t>(r) * kWm2Size, kWm2Size);
      out_->cells[r * kOut + kWm2Size] = kCostUnknown;
    }
    std::memset(out_->cells + static_cast<std::ptrdiff_t>(kWm2Size) * kOut, kCostUnknown, kOut);
    out_->origin_x_m = grid_->origin_x();
    out_->origin_y_m = grid_->origin_y();
    out_->utm_zone = static_cast<std::uint8_t>(memory_->origin().utm_zone);
    out_->north = memory_->origin().north ? 1 : 0;
    ++out_->generation;
    dirty_ = false;
  }
  out_->stamp_ns = now;
  grid_out_.write(*out_);
  ++counters_.grids_published;
  layers_.cycle(*grid_, now, memory_->origin().utm_zone, memory_->origin().north);
}

void Wm2Node::fill_module_status(std::uint8_t (&bytes)[rcs::kModuleStatusBytes]) {
  write_wm_status(counters_, out_->generation, bytes);
  const rcs::SavedResult& save = save_.result();
  const rcs::SavedResult& checkpoint = checkpoint_.result();
  const rcs::SavedError e = !save.ok()         ? save.error
                            : !checkpoint.ok() ? checkpoint.error
                                               : load_->error;
  put_status_u32(bytes, kStatusMemoryError, static_cast<std::uint64_t>(e));
  put_status_u32(bytes, kStatusLoadFailures, counters_.load_failures);
  put_status_u32(bytes, kStatusSaves, counters_.saves);
  put_status_u32(bytes, kStatusSaveFailures, counters_.save_failures);
  put_status_u32(bytes, kStatusCheckpoints, counters_.checkpoints);
  put_status_u32(
      bytes, kStatusCheckpointFailures,
      static_cast<std::uint64_t>(counters_.checkpoint_failures) + counters_.checkpoints_skipped);
}

}  // namespace traverse::mapping::wm
