#include "firmware_like/boards/demo/demo_board.hpp"

#include <cstdio>
#include <ostream>

#include "firmware_like/boards/demo/demo_types.hpp"
#include "firmware_like/boards/demo/hierarchy_table.hpp"
#include "firmware_like/rcs/channel_config.hpp"

namespace traverse::boards {

namespace {
constexpr std::size_t kGroup50Hz = 0;
constexpr std::size_t kGroup10Hz = 1;
constexpr std::size_t kGroup5Hz = 2;
constexpr rcs::Nanos kStatusInterval = rcs::kNanosPerSecond;
constexpr rcs::Nanos kStopGrace = 500 * rcs::kNanosPerMilli;  // lets the stop command propagate

// printf into a stream: the tables below are column-aligned.
template <class... Args>
void print(std::ostream& out, const char* format, Args... args) {
  char line[256];
  std::snprintf(line, sizeof line, format, args...);
  out << line;
}

double to_micros(rcs::Nanos t) {
  return static_cast<double>(t) / 1e3;
}
}  // namespace

DemoBoard::DemoBoard() : executive_(kRateGroups) {}

bool DemoBoard::init(const std::string& config_path, const std::string& shm_suffix,
                     std::string* error) {
  rcs::ConfigError config_error;
  if (!rcs::load_channel_placement(config_path, demo_message_types(), placement_, config_error)) {
    *error = config_error.to_string();
    return false;
  }
  for (rcs::ChannelSpec& spec : placement_.channels) {
    if (spec.storage == rcs::ChannelStorage::kShm)
      spec.endpoint += shm_suffix;
  }
  if (!store_.init(placement_, rcs::ShmRole::kCreate, error))
    return false;
  return bind_all(error);
}

bool DemoBoard::bind_all(std::string* error) {
  struct Wiring {
    const char* name;
    rcs::Node* node;
  };
  const Wiring modules[] = {{"source", &source_}, {"filter", &filter_}, {"decider", &decider_}};

  for (const Wiring& module : modules) {
    const std::string prefix = module.name;
    rcs::ChannelReader<rcs::NodeCommand> command_in;
    rcs::ChannelWriter<rcs::NodeStatus> status_out;
    rcs::ChannelWriter<rcs::NodeCommand> command_out;
    rcs::ChannelReader<rcs::NodeStatus> status_in;
    if (!store_.reader(prefix + ".command", command_in, error) ||
        !store_.writer(prefix + ".status", status_out, error) ||
        !store_.writer(prefix + ".command", command_out, error) ||
        !store_.reader(prefix + ".status", status_in, error)) {
      return false;
    }
    module.node->bind_command(command_in);
    module.node->bind_status(status_out);
    supervisor_.subordinates().add(module.name, command_out, status_in);
  }

  rcs::ChannelReader<rcs::NodeCommand> supervisor_command;
  rcs::ChannelWriter<rcs::NodeStatus> supervisor_status;
  rcs::ChannelWriter<rcs::HierarchyStatus> hierarchy_out;
  rcs::ChannelWriter<DemoSample> samples_out;
  rcs::ChannelReader<DemoSample> samples_in;
  rcs::ChannelWriter<DemoEstimate> estimate_out;
  rcs::ChannelReader<DemoEstimate> estimate_in;
  rcs::ChannelWriter<DemoDecision> decision_out;
  if (!store_.reader("supervisor.command", supervisor_command, error) ||
      !store_.writer("supervisor.command", operator_command_, error) ||
      !store_.writer("supervisor.status", supervisor_status, error) ||
      !store_.writer("hierarchy", hierarchy_out, error) ||
      !store_.reader("hierarchy", hierarchy_in_, error) ||
      !store_.writer("demo.samples", samples_out, error) ||
      !store_.reader("demo.samples", samples_in, error) ||
      !store_.writer("demo.estimate", estimate_out, error) ||
      !store_.reader("demo.estimate", estimate_in, error) ||
      !store_.reader("demo.estimate", estimate_watch_, error) ||
      !store_.writer("demo.decision", decision_out, error) ||
      !store_.reader("demo.decision", decision_in_, error)) {
    return false;
  }
  supervisor_.bind_command(supervisor_command);
  supervisor_.bind_status(supervisor_status);
  supervisor_.subordinates().bind_hierarchy(hierarchy_out);
  source_.bind_samples(samples_out);
  filter_.bind(samples_in, estimate_out);
  decider_.bind(estimate_in, decision_out);

  // Producers before consumers within a rate group; the supervisor last, so it sees this
  // cycle's heartbeats.
  const bool added = executive_.add(kGroup50Hz, source_) && executive_.add(kGroup10Hz, filter_) &&
                     executive_.add(kGroup5Hz, decider_) && executive_.add(kGroup5Hz, supervisor_);
  if (!added || !executive_.valid()) {
    *error = "demo board: the executive refused its rate-group table";
    return false;
  }
  return true;
}

void DemoBoard::send_to_supervisor(rcs::CommandVerb verb) {
  rcs::NodeCommand command;
  if (++operator_serial_ == 0)
    operator_serial_ = 1;  // 0 means "no command"
  command.serial = operator_serial_;
  command.verb = verb;
  operator_command_.write(command);
}

void DemoBoard::start_lockstep() {
  executive_.start_lockstep(virtual_clock_, 0);
  send_to_supervisor(rcs::CommandVerb::kStart);
}

rcs::HierarchyStatus DemoBoard::read_hierarchy() {
  hierarchy_in_.read(hierarchy_);
  return hierarchy_;
}

DemoDecision DemoBoard::read_decision() {
  decision_in_.read(decision_);
  return decision_;
}

int DemoBoard::run(const DemoRunOptions& options, const std::atomic<bool>& stop,
                   std::ostream& out) {
  print_memory(out);
  if (options.lockstep) {
    run_lockstep(options, stop, out);
  } else if (!run_real_time(options, stop, out)) {
    return 1;
  }
  print_hierarchy(-1, out);
  print_summary(options.lockstep, out);
  if (supervisor_.fatal_fault()) {
    out << "FAULT: the supervisor saw a node dead or in error (see the hierarchy above)\n";
    return 3;
  }
  return 0;
}

void DemoBoard::run_lockstep(const DemoRunOptions& options, const std::atomic<bool>& stop,
                             std::ostream& out) {
  start_lockstep();
  const auto end = static_cast<rcs::Nanos>(options.seconds * 1e9);
  for (rcs::Nanos t = kStatusInterval; !stop.load(); t += kStatusInterval) {
    const rcs::Nanos until = t < end ? t : end;
    executive_.run_lockstep_until(until);
    if (options.live_status)
      print_hierarchy(until, out);
    if (until == end)
      break;
  }
  send_to_supervisor(rcs::CommandVerb::kStop);
  executive_.run_lockstep_until(virtual_clock_.now() + kStopGrace);
}

bool DemoBoard::run_real_time(const DemoRunOptions& options, const std::atomic<bool>& stop,
                              std::ostream& out) {
  rcs::Executive::RealTimeOptions rt;
  rt.try_sched_fifo = options.real_time_priority;
  rt.try_mlockall = options.real_time_priority;
  std::string warnings;
  send_to_supervisor(rcs::CommandVerb::kStart);
  if (!executive_.start_real_time(monotonic_clock_, rt, &warnings)) {
    out << "error: the executive could not start its threads\n" << warnings;
    return false;
  }
  if (!warnings.empty())
    out << "warning: " << warnings << (warnings.back() == '\n' ? "" : "\n");

  const rcs::Nanos start = monotonic_clock_.now();
  const auto end = start + static_cast<rcs::Nanos>(options.seconds * 1e9);
  rcs::Nanos next_status = start + kStatusInterval;
  // The main thread only watches: 50 ms naps keep Ctrl-C responsive.
  while (!stop.load() && monotonic_clock_.now() < end) {
    monotonic_clock_.sleep_until(monotonic_clock_.now() + 50 * rcs::kNanosPerMilli);
    if (options.live_status && monotonic_clock_.now() >= next_status) {
      print_hierarchy(next_status - start, out);
      next_status += kStatusInterval;
    }
  }
  if (stop.load())
    out << "stop requested: stopping the modules\n";
  send_to_supervisor(rcs::CommandVerb::kStop);
  monotonic_clock_.sleep_until(monotonic_clock_.now() + kStopGrace);
  executive_.request_stop();
  executive_.join();
  return true;
}

void DemoBoard::print_memory(std::ostream& out) const {
  out << store_.summary();
  print(out, "memory: %zu bytes in channels, %zu bytes in the board (nodes, executive, tables)\n",
        store_.memory_bytes(), sizeof(*this));
}

void DemoBoard::print_hierarchy(rcs::Nanos t, std::ostream& out) {
  const rcs::HierarchyStatus h = read_hierarchy();
  if (t >= 0) {
    print(out, "\n[t = %6.1f s] hierarchy\n", rcs::to_seconds(t));
  } else {
    out << "\nfinal hierarchy\n";
  }
  print_hierarchy_table(h, out);
  const DemoDecision d = read_decision();
  // Through the channel, not from the filter: in real time the filter runs on another thread.
  estimate_watch_.read(estimate_seen_);
  const DemoEstimate& est = estimate_seen_;
  print(out, "  data: samples used %llu, missed %llu, bad %llu; estimate %+.3f; decisions %llu\n",
        static_cast<unsigned long long>(est.samples_used),
        static_cast<unsigned long long>(est.samples_missed),
        static_cast<unsigned long long>(est.bad_samples), est.mean,
        static_cast<unsigned long long>(d.decisions));
}

void DemoBoard::print_summary(bool lockstep, std::ostream& out) {
  out << "\ntiming summary (" << (lockstep ? "lockstep, virtual clock" : "real time") << ")\n";
  print(out, "  %-6s %10s %8s %6s %9s %30s\n", "group", "period ms", "cycles", "slips", "overruns",
        "wake-up lateness p50/p99/max us");
  for (std::size_t g = 0; g < executive_.group_count(); ++g) {
    const rcs::RateGroupSpec& spec = executive_.group_spec(g);
    const rcs::Executive::GroupStats stats = executive_.group_stats(g);
    const rcs::LatencyHistogram& lateness = executive_.lateness(g);
    char wake[48] = "-";
    if (!lockstep) {
      std::snprintf(wake, sizeof wake, "%.0f/%.0f/%.0f", to_micros(lateness.percentile(50)),
                    to_micros(lateness.percentile(99)), to_micros(lateness.max()));
    }
    print(out, "  %-6s %10.1f %8llu %6llu %9llu %30s\n", spec.name,
          static_cast<double>(spec.period) / static_cast<double>(spec.period_divisor) / 1e6,
          static_cast<unsigned long long>(stats.cycles),
          static_cast<unsigned long long>(stats.slips),
          static_cast<unsigned long long>(stats.overruns), wake);
  }
  print(out, "  %-12s %8s %26s %16s\n", "node", "cycles", "compute min/mean/max us",
        "deadline misses");
  const rcs::Periodic* nodes[] = {&source_, &filter_, &decider_, &supervisor_};
  for (const rcs::Periodic* node : nodes) {
    const rcs::CycleStats& s = node->stats();
    char compute[48];
    std::snprintf(compute, sizeof compute, "%.1f/%.1f/%.1f", to_micros(s.min_or_zero()),
                  to_micros(s.mean()), to_micros(s.max));
    print(out, "  %-12s %8llu %26s %16u\n", node->name(), static_cast<unsigned long long>(s.cycles),
          compute, s.deadline_misses);
  }
}

}  // namespace traverse::boards
