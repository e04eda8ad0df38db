#include "perception/sp2/sp2_node.hpp"

#include <cmath>
#include <cstring>

#include "perception/contact/contact_detector.hpp"

namespace traverse::perception {

Sp2Node::Sp2Node(const TerrainLearnerParams& params, const char* name)
    : Node(name),
      learner_(params),
      points_(std::make_unique<msg::LabelledPoints>()),
      contact_(std::make_unique<msg::CostCellBatch>()),
      terrain_(std::make_unique<msg::CostCellBatch>()) {}

void Sp2Node::bind(std::array<rcs::ChannelReader<msg::LabelledPoints>, kSp2Eyes> points,
                   rcs::ChannelReader<msg::LocalPose> pose,
                   rcs::ChannelReader<msg::CostCellBatch> contact,
                   rcs::ChannelWriter<msg::CostCellBatch> terrain) {
  points_in_ = points;
  pose_in_ = pose;
  contact_in_ = contact;
  terrain_out_ = terrain;
}

rcs::NodeState Sp2Node::on_command(const rcs::NodeCommand& command) {
  if (rcs::NodeState state; rcs::running_verb(command, running_, state))
    return state;
  if (command.verb == msg::kClearMap) {  // the supervisor's "clear maps": keep the models
    learner_.clear_map();
    return rcs::NodeState::kDone;
  }
  return rcs::NodeState::kError;
}

void Sp2Node::always(const rcs::CycleContext& context) {
  msg::LocalPose pose;
  if (pose_in_.valid() && pose_in_.read(pose).is_new() && pose.valid != 0) {
    pose_ = pose;
    have_pose_ = true;
  }
  if (!running_ || !have_pose_)
    return;
  ++counters_.cycles;
  learner_.drive(pose_.x_m, pose_.y_m, pose_.yaw_rad);
  const TerrainLearnerParams& p = learner_.params();
  const bool moving = std::fabs(pose_.speed_mps) >= p.min_speed_mps &&
                      std::fabs(pose_.yaw_rate_rad_s) <= p.max_turn_rate_rad_s;
  for (rcs::ChannelReader<msg::LabelledPoints>& in : points_in_) {
    if (!in.valid())
      continue;
    const rcs::ReadResult r = in.read(*points_);
    counters_.frames_missed += r.missed;
    if (!r.is_new())
      continue;
    learner_.learn(*points_, moving);
    ++counters_.frames;
  }
  // Bumper hits: SPc's lethal cells. Every queued batch, so none is lost between cycles.
  while (contact_in_.valid()) {
    const rcs::ReadResult r = contact_in_.read(*contact_);
    counters_.contact_missed += r.missed;
    if (!r.is_new())
      break;
    const std::size_t n = contact_->count < msg::kCostCellBatchCapacity
                              ? contact_->count
                              : msg::kCostCellBatchCapacity;
    for (std::size_t i = 0; i < n; ++i) {
      const msg::CostCell& c = contact_->cells[i];
      if (c.cost == kContactLethalCost) {
        learner_.bump(c.x_m, c.y_m);
        ++counters_.bumps;
      }
    }
  }
  if (learner_.publish(context.now, *terrain_) > 0 && terrain_out_.valid()) {
    terrain_out_.write(*terrain_);
    ++counters_.batches;
    counters_.cells += terrain_->count;
  }
}

void Sp2Node::fill_module_status(std::uint8_t (&bytes)[rcs::kModuleStatusBytes]) {
  // Layout (little-endian as in memory): u32 models, u32 frames, u32 examples, u32 footprint
  // passes, u32 bumper cells, u32 cells sent, u32 cells deferred.
  std::memset(bytes, 0, sizeof bytes);
  const TerrainCounters& c = learner_.counters();
  const std::uint32_t words[7] = {static_cast<std::uint32_t>(learner_.models().count),
                                  static_cast<std::uint32_t>(counters_.frames),
                                  static_cast<std::uint32_t>(c.examples),
                                  static_cast<std::uint32_t>(c.passes),
                                  static_cast<std::uint32_t>(c.bump_cells),
                                  static_cast<std::uint32_t>(c.cells_sent),
                                  static_cast<std::uint32_t>(c.cells_deferred)};
  static_assert(sizeof words <= rcs::kModuleStatusBytes);
  std::memcpy(bytes, words, sizeof words);
}

}  // namespace traverse::perception
