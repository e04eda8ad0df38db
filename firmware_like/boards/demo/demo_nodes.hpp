// The demo controller's three modules, standing in for the SP -> WM -> BG chain until the real
// modules exist (issue: foundation). Each algorithm is a plain class; each node only binds it to
// channels. Rates: source 50 Hz, filter 10 Hz, decider 5 Hz. The demo's supervisor passes the
// operator's start and stop down; its serials, heartbeat watching and hierarchy are the kernel's
// (rcs::SubordinateTable, the mechanism the BG2 supervisor is built on too).
#pragma once

#include <cstdint>

#include "firmware_like/boards/demo/demo_messages.hpp"
#include "firmware_like/rcs/channel.hpp"
#include "firmware_like/rcs/node.hpp"
#include "firmware_like/rcs/supervisor.hpp"

namespace traverse::boards {

// A slow sine with deterministic noise, so runs are repeatable.
class SignalGenerator {
 public:
  double sample(rcs::Nanos t);

 private:
  std::uint32_t noise_state_ = 12345;
};

// Mean, min and max of the samples seen since the last take().
class WindowStatistics {
 public:
  void add(double value);
  bool empty() const { return count_ == 0; }
  std::uint64_t count() const { return count_; }
  double mean() const { return count_ == 0 ? 0.0 : sum_ / static_cast<double>(count_); }
  double min() const { return min_; }
  double max() const { return max_; }
  void reset();

 private:
  std::uint64_t count_ = 0;
  double sum_ = 0.0;
  double min_ = 0.0;
  double max_ = 0.0;
};

class SourceNode : public rcs::Node {
 public:
  SourceNode() : Node("source") {}
  void bind_samples(rcs::ChannelWriter<DemoSample> out) { samples_out_ = out; }

 protected:
  rcs::NodeState execute(const rcs::CycleContext& context) override;

 private:
  SignalGenerator generator_;
  rcs::ChannelWriter<DemoSample> samples_out_;
  std::uint64_t sequence_ = 0;
};

class FilterNode : public rcs::Node {
 public:
  FilterNode() : Node("filter") {}
  void bind(rcs::ChannelReader<DemoSample> in, rcs::ChannelWriter<DemoEstimate> out) {
    samples_in_ = in;
    estimate_out_ = out;
  }
  const DemoEstimate& estimate() const { return estimate_; }

 protected:
  rcs::NodeState execute(const rcs::CycleContext& context) override;
  void fill_module_status(std::uint8_t (&bytes)[rcs::kModuleStatusBytes]) override;

 private:
  rcs::ChannelReader<DemoSample> samples_in_;
  rcs::ChannelWriter<DemoEstimate> estimate_out_;
  WindowStatistics window_;
  DemoEstimate estimate_;
};

class DeciderNode : public rcs::Node {
 public:
  DeciderNode() : Node("decider") {}
  void bind(rcs::ChannelReader<DemoEstimate> in, rcs::ChannelWriter<DemoDecision> out) {
    estimate_in_ = in;
    decision_out_ = out;
  }

 protected:
  rcs::NodeState execute(const rcs::CycleContext& context) override;

 private:
  rcs::ChannelReader<DemoEstimate> estimate_in_;
  rcs::ChannelWriter<DemoDecision> decision_out_;
  DemoDecision decision_;
  double previous_mean_ = 0.0;
};

// Starts and stops the three modules when the operator starts and stops it, and publishes the
// hierarchy. It runs last in its rate group, so it sees this cycle's heartbeats.
class DemoSupervisor : public rcs::Node {
 public:
  explicit DemoSupervisor(rcs::HeartbeatLimits limits = {})
      : Node("supervisor"), subordinates_("supervisor", limits) {}
  rcs::SubordinateTable& subordinates() { return subordinates_; }
  const rcs::SubordinateTable& subordinates() const { return subordinates_; }
  // True once any module has been dead or in error.
  bool fatal_fault() const { return subordinates_.fatal_fault(); }

 protected:
  rcs::NodeState on_command(const rcs::NodeCommand& command) override;
  rcs::NodeState execute(const rcs::CycleContext&) override { return rcs::NodeState::kExec; }
  void always(const rcs::CycleContext& context) override;

 private:
  rcs::SubordinateTable subordinates_;
};

}  // namespace traverse::boards
