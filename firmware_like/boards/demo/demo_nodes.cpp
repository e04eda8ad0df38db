#include "firmware_like/boards/demo/demo_nodes.hpp"

#include <cmath>
#include <cstring>
#include <numbers>

namespace traverse::boards {

double SignalGenerator::sample(rcs::Nanos t) {
  // xorshift32: cheap, allocation-free and the same on every target
  noise_state_ ^= noise_state_ << 13;
  noise_state_ ^= noise_state_ >> 17;
  noise_state_ ^= noise_state_ << 5;
  const double noise = (static_cast<double>(noise_state_ % 1000) / 1000.0 - 0.5) * 0.1;
  return std::sin(2.0 * std::numbers::pi * 0.2 * rcs::to_seconds(t)) + noise;
}

void WindowStatistics::add(double value) {
  if (count_ == 0) {
    min_ = max_ = value;
  } else {
    min_ = value < min_ ? value : min_;
    max_ = value > max_ ? value : max_;
  }
  sum_ += value;
  ++count_;
}

void WindowStatistics::reset() {
  *this = WindowStatistics{};
}

rcs::NodeState SourceNode::execute(const rcs::CycleContext& context) {
  DemoSample sample;
  sample.sequence = sequence_++;
  sample.stamp_ns = context.now;
  sample.value = generator_.sample(context.now);
  sample.checksum = demo_sample_checksum(sample.sequence, sample.value);
  samples_out_.write(sample);
  return rcs::NodeState::kExec;
}

rcs::NodeState FilterNode::execute(const rcs::CycleContext& context) {
  DemoSample sample;
  for (;;) {
    const rcs::ReadResult result = samples_in_.read(sample);
    if (result.status == rcs::ReadStatus::kNoNew)
      break;
    if (result.status == rcs::ReadStatus::kBusy)
      break;  // try again next cycle
    estimate_.samples_missed += result.missed;
    if (sample.checksum != demo_sample_checksum(sample.sequence, sample.value)) {
      ++estimate_.bad_samples;
      continue;
    }
    window_.add(sample.value);
  }
  if (!window_.empty()) {
    estimate_.samples_used += window_.count();
    estimate_.mean = window_.mean();
    estimate_.min = window_.min();
    estimate_.max = window_.max();
    estimate_.stamp_ns = context.now;
    estimate_out_.write(estimate_);
    window_.reset();
  }
  return rcs::NodeState::kExec;
}

void FilterNode::fill_module_status(std::uint8_t (&bytes)[rcs::kModuleStatusBytes]) {
  static_assert(3 * sizeof(std::uint64_t) <= rcs::kModuleStatusBytes);
  std::memcpy(bytes, &estimate_.samples_used, sizeof(std::uint64_t));
  std::memcpy(bytes + 8, &estimate_.samples_missed, sizeof(std::uint64_t));
  std::memcpy(bytes + 16, &estimate_.bad_samples, sizeof(std::uint64_t));
}

rcs::NodeState DeciderNode::execute(const rcs::CycleContext& context) {
  DemoEstimate estimate;
  if (estimate_in_.read(estimate).is_new()) {
    const double change = estimate.mean - previous_mean_;
    decision_.direction = change > 0.01 ? 1 : (change < -0.01 ? -1 : 0);
    decision_.setpoint = estimate.mean;
    previous_mean_ = estimate.mean;
    ++decision_.decisions;
    decision_.stamp_ns = context.now;
    decision_out_.write(decision_);
  }
  return rcs::NodeState::kExec;
}

rcs::NodeState DemoSupervisor::on_command(const rcs::NodeCommand& command) {
  switch (command.verb) {
    case rcs::CommandVerb::kInit:
    case rcs::CommandVerb::kStop:
      subordinates_.command_all(command.verb);
      return rcs::NodeState::kDone;
    case rcs::CommandVerb::kStart:
      subordinates_.command_all(rcs::CommandVerb::kStart);
      return rcs::NodeState::kExec;
    default:
      return rcs::NodeState::kError;
  }
}

void DemoSupervisor::always(const rcs::CycleContext& context) {
  subordinates_.poll_all(context.now);
  subordinates_.publish(*this, context.now);
}

}  // namespace traverse::boards
