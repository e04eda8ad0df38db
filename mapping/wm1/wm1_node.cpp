#include "mapping/wm1/wm1_node.hpp"

#include <cmath>
#include <cstring>
#include <span>

#include "mapping/world_model/batch_insert.hpp"
#include "mapping/world_model/wm_status.hpp"

namespace traverse::mapping::wm {

Wm1Node::Wm1Node(const WmCommonConfig& config, const cells::FusionParams& fusion)
    : Node("wm1"),
      config_(config),
      fusion_(fusion),
      grid_(std::make_unique<Wm1Grid>(kWm1CellSize)),
      batch_(std::make_unique<msg::CostCellBatch>()),
      out_(std::make_unique<msg::LocalCostGrid>()),
      raster_(std::make_unique<std::array<Cost, Wm1Grid::kCells>>()) {
  out_->cell_size_m = kWm1CellSize;
  std::memset(out_->cells, kCostUnknown, sizeof(out_->cells));
}

void Wm1Node::bind(rcs::ChannelReader<msg::LocalPose> pose,
                   rcs::ChannelWriter<msg::LocalCostGrid> grid) {
  pose_in_ = pose;
  grid_out_ = grid;
}

bool Wm1Node::add_batch_input(rcs::ChannelReader<msg::CostCellBatch> batches) {
  if (input_count_ >= kMaxBatchInputs || !batches.valid())
    return false;
  inputs_[static_cast<std::size_t>(input_count_++)] = std::move(batches);
  return true;
}

rcs::NodeState Wm1Node::on_command(const rcs::NodeCommand& command) {
  if (rcs::NodeState state; rcs::running_verb(command, running_, state))
    return state;
  if (command.verb == msg::kClearMap) {
    grid_->reset(have_pose_ ? pose_.x_m : 0.0, have_pose_ ? pose_.y_m : 0.0);
    first_publish_ = true;  // publish the cleared map at the next cycle
    return rcs::NodeState::kDone;
  }
  set_error_code(static_cast<std::uint32_t>(msg::WmError::kNotSupported));
  return rcs::NodeState::kError;
}

void Wm1Node::always(const rcs::CycleContext& context) {
  if (!running_)
    return;
  msg::LocalPose pose;
  if (pose_in_.read(pose).is_new() && pose.valid != 0 && std::isfinite(pose.x_m) &&
      std::isfinite(pose.y_m) && std::isfinite(pose.yaw_rad)) {
    pose_ = pose;
    have_pose_ = true;
  }
  if (!have_pose_) {
    // Nowhere to put anything yet: drain the queues so old batches are not inserted later.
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

  const int old_col = grid_->origin_col(), old_row = grid_->origin_row();
  grid_->scroll_to(pose_.x_m, pose_.y_m);
  bool changed = first_publish_ || grid_->origin_col() != old_col || grid_->origin_row() != old_row;

  CellRect touched;
  const auto identity = [](Point2d p) { return p; };
  for (int i = 0; i < input_count_; ++i) {
    rcs::ChannelReader<msg::CostCellBatch>& input = inputs_[static_cast<std::size_t>(i)];
    for (int n = 0; n < config_.max_batches_per_input; ++n) {
      const rcs::ReadResult r = input.read(*batch_);
      counters_.batches_missed += r.missed;
      if (!r.is_new())
        break;
      if (batch_->frame != msg::MapFrame::kLocal) {
        ++counters_.batches_refused;
        continue;
      }
      const BatchStats s =
          insert_batch<kWm1Size>(*grid_, *batch_, identity, config_.height_obstacle_cost, fusion_);
      ++counters_.batches;
      counters_.cells_inserted += static_cast<std::uint64_t>(s.cost_inserted);
      counters_.heights_inserted += static_cast<std::uint64_t>(s.height_inserted);
      counters_.cells_outside += static_cast<std::uint64_t>(s.outside);
      counters_.cells_rejected += static_cast<std::uint64_t>(s.rejected);
      merge_rect(touched, s.touched);
    }
  }

  // Learning by experience: the ground under the vehicle carried it.
  if (footprint_gate_.should_vote(pose_.x_m, pose_.y_m, config_.footprint)) {
    const int voted =
        cells::drive_over(*grid_, config_.footprint, pose_.x_m, pose_.y_m, pose_.yaw_rad, fusion_);
    counters_.footprint_cells += static_cast<std::uint64_t>(voted);
    merge_rect(touched,
               footprint_rect(*grid_, config_.footprint, pose_.x_m, pose_.y_m, pose_.yaw_rad));
  }
  changed = fuse_changed(*grid_, touched, fusion_) || changed;

  if (changed) {
    grid_->write_raster(std::span<Cost, Wm1Grid::kCells>(*raster_), cells::fused_cost);
    std::memcpy(out_->cells, raster_->data(), sizeof(out_->cells));
    out_->origin_x_m = grid_->origin_x();
    out_->origin_y_m = grid_->origin_y();
    ++out_->generation;
    first_publish_ = false;
  }
  out_->stamp_ns = context.now;
  grid_out_.write(*out_);
  ++counters_.grids_published;
  layers_.cycle(*grid_, context.now);
}

void Wm1Node::fill_module_status(std::uint8_t (&bytes)[rcs::kModuleStatusBytes]) {
  write_wm_status(counters_, out_->generation, bytes);
}

}  // namespace traverse::mapping::wm
