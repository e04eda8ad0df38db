#include "perception/spc/spc_node.hpp"

#include <cstring>

namespace traverse::perception {

void SpcNode::always(const rcs::CycleContext&) {
  msg::LocalPose pose;
  if (pose_in_.read(pose).is_new() && pose.valid != 0) {
    pose_ = pose;
    have_pose_ = true;
  }
  msg::VehicleStatus status;
  if (status_in_.read(status).is_new()) {
    status_ = status;
    new_status_ = true;
  }
}

rcs::NodeState SpcNode::execute(const rcs::CycleContext&) {
  // Only a new status is news: the detector's edges (bumper pressed, slip started) compare one
  // status with the one before, so feeding the same status twice would hide nothing but would
  // count a stale reading as a fresh one.
  if (!new_status_ || !have_pose_)
    return rcs::NodeState::kExec;
  new_status_ = false;
  events_ = detector_.update(status_, pose_);
  ++counters_.cycles_run;
  counters_.bumper_hits += events_.bumper_hit ? 1u : 0u;
  counters_.infrared_cycles += (events_.infrared_left || events_.infrared_right) ? 1u : 0u;
  counters_.slip_starts += events_.slip_started ? 1u : 0u;
  counters_.hill_cycles += events_.hill ? 1u : 0u;
  counters_.push_cycles += events_.pushing ? 1u : 0u;
  const msg::CostCellBatch& cells = detector_.cells();
  counters_.dropped_cells += cells.dropped;
  if (cells.count > 0 && contact_out_.valid()) {
    contact_out_.write(cells);
    ++counters_.batches;
    counters_.cells += cells.count;
  }
  return rcs::NodeState::kExec;
}

void SpcNode::fill_module_status(std::uint8_t (&bytes)[rcs::kModuleStatusBytes]) {
  // Layout (little-endian as in memory): u8 events of the last cycle (SpcEventBits), u8 bumper
  // bits, u16 slip ratio x 1000 (signed), then u32 bumper hits, slip starts, infrared cycles,
  // hill cycles, push cycles, batches; f32 largest motor current.
  std::memset(bytes, 0, sizeof bytes);
  const ContactEvents& e = events_;
  bytes[0] = static_cast<std::uint8_t>(
      (e.bumper_hit ? kSpcBumperHit : 0) | (e.infrared_left ? kSpcInfraredLeft : 0) |
      (e.infrared_right ? kSpcInfraredRight : 0) | (e.slipping ? kSpcSlipping : 0) |
      (e.resisting ? kSpcResisting : 0) | (e.hill ? kSpcHill : 0) | (e.pushing ? kSpcPushing : 0));
  bytes[1] = e.bumper_bits;
  double slip = e.slip_ratio * 1000.0;
  slip = slip > 32767.0 ? 32767.0 : (slip < -32768.0 ? -32768.0 : slip);
  const auto slip_milli = static_cast<std::int16_t>(slip);
  std::memcpy(bytes + 2, &slip_milli, 2);
  const std::uint32_t words[6] = {
      counters_.bumper_hits, counters_.slip_starts, counters_.infrared_cycles,
      counters_.hill_cycles, counters_.push_cycles, static_cast<std::uint32_t>(counters_.batches)};
  std::memcpy(bytes + 4, words, sizeof words);
  const auto current = static_cast<float>(e.motor_current_a);
  std::memcpy(bytes + 28, &current, 4);
}

}  // namespace traverse::perception
