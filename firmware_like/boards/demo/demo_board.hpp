// The demo controller board: a supervisor and three modules at 50, 10 and 5 Hz, exchanging
// messages through local and shared-memory channels placed by a config file, run by the
// executive in real time or lockstep (issue: foundation; DESIGN.md sections 1, 3 and 4).
// It proves the kernel end to end until the real hierarchy replaces these modules.
#pragma once

#include <atomic>
#include <cstddef>
#include <iosfwd>
#include <string>

#include "firmware_like/boards/demo/demo_messages.hpp"
#include "firmware_like/boards/demo/demo_nodes.hpp"
#include "firmware_like/rcs/channel_spec.hpp"
#include "firmware_like/rcs/channel_store.hpp"
#include "firmware_like/rcs/clock.hpp"
#include "firmware_like/rcs/executive.hpp"

namespace traverse::boards {

struct DemoRunOptions {
  double seconds = 10.0;
  bool lockstep = false;
  bool real_time_priority = true;  // try SCHED_FIFO and mlockall (warns when not permitted)
  bool live_status = true;         // print the hierarchy once a second
};

class DemoBoard {
 public:
  // Offsets spread the groups so they do not all wake at the same instant.
  static constexpr rcs::RateGroupSpec kRateGroups[] = {
      rcs::rate_group_hz("50Hz", 50, 0, 30),
      rcs::rate_group_hz("10Hz", 10, 1 * rcs::kNanosPerMilli, 20),
      rcs::rate_group_hz("5Hz", 5, 2 * rcs::kNanosPerMilli, 10),
  };

  DemoBoard();
  DemoBoard(const DemoBoard&) = delete;
  DemoBoard& operator=(const DemoBoard&) = delete;

  // Start-up: loads the placement, creates the channels (shm segments included) and binds every
  // node. `shm_suffix` is appended to each shm segment name, so instances can run side by side.
  bool init(const std::string& config_path, const std::string& shm_suffix, std::string* error);

  // Runs for options.seconds (wall or virtual time) or until `stop` is set, then stops the
  // modules through the supervisor and prints the timing summary. Returns the exit code:
  // 0, or 3 when the supervisor saw a fatal fault.
  int run(const DemoRunOptions& options, const std::atomic<bool>& stop, std::ostream& out);

  // Lockstep access for tests: start, send the operator's start command, step.
  void start_lockstep();
  rcs::Nanos step() { return executive_.step(); }
  void send_to_supervisor(rcs::CommandVerb verb);

  // What an outside observer sees, read from the channels.
  rcs::HierarchyStatus read_hierarchy();
  DemoDecision read_decision();
  // The filter's state itself: lockstep only (in real time the filter runs on another thread).
  DemoEstimate estimate() const { return filter_.estimate(); }
  const DemoSupervisor& supervisor() const { return supervisor_; }
  const rcs::ChannelStore& store() const { return store_; }
  // Channels plus the board itself (nodes, executive, supervisor tables).
  std::size_t memory_bytes() const { return store_.memory_bytes() + sizeof(*this); }

 private:
  bool bind_all(std::string* error);
  void print_memory(std::ostream& out) const;
  void print_hierarchy(rcs::Nanos t, std::ostream& out);
  void print_summary(bool lockstep, std::ostream& out);
  void run_lockstep(const DemoRunOptions& options, const std::atomic<bool>& stop,
                    std::ostream& out);
  bool run_real_time(const DemoRunOptions& options, const std::atomic<bool>& stop,
                     std::ostream& out);

  rcs::ChannelPlacement placement_;
  rcs::ChannelStore store_;
  SourceNode source_;
  FilterNode filter_;
  DeciderNode decider_;
  DemoSupervisor supervisor_;
  // Declared before the executive, so they outlive its threads.
  rcs::VirtualClock virtual_clock_;
  rcs::MonotonicClock monotonic_clock_;
  rcs::Executive executive_;

  // The operator's side: commands in, hierarchy and results out.
  rcs::ChannelWriter<rcs::NodeCommand> operator_command_;
  rcs::ChannelReader<rcs::HierarchyStatus> hierarchy_in_;
  rcs::ChannelReader<DemoDecision> decision_in_;
  rcs::ChannelReader<DemoEstimate> estimate_watch_;
  rcs::HierarchyStatus hierarchy_;
  DemoDecision decision_;
  DemoEstimate estimate_seen_;
  std::uint32_t operator_serial_ = 0;
};

}  // namespace traverse::boards
