// Wake-up latency of the real-time executive (DESIGN.md section 3: absolute-time sleeps that do
// not drift), side by side with a naive peer loop that sleeps a relative period after each cycle.
// Prints a table per rate group (50 Hz, 1 kHz), idle and with a CPU-burning thread, and ratios.
#include <pthread.h>
#include <sched.h>
#include <sys/prctl.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>

#include "firmware_like/rcs/clock.hpp"
#include "firmware_like/rcs/executive.hpp"
#include "firmware_like/rcs/latency_histogram.hpp"
#include "firmware_like/rcs/periodic.hpp"

namespace {

using traverse::rcs::Clock;
using traverse::rcs::CycleContext;
using traverse::rcs::Executive;
using traverse::rcs::LatencyHistogram;
using traverse::rcs::MonotonicClock;
using traverse::rcs::Nanos;
using traverse::rcs::Periodic;
using traverse::rcs::RateGroupSpec;
using traverse::rcs::steady_now;
namespace rcs = traverse::rcs;

constexpr int kPriority = 80;

struct Options {
  double seconds = 60.0;
  bool idle = true;
  bool load = true;
  bool rate50 = true;
  bool rate1k = true;
  bool fifo = true;
  bool mlock = true;
};

void print_help() {
  std::printf(
      "wakeup_latency: wake-up lateness of the Traverse executive vs a naive sleep_for loop\n"
      "\n"
      "  --seconds N   length of each configuration (default 60)\n"
      "  --idle        only the idle configurations\n"
      "  --load        only the configurations with a CPU-burning thread on the other core\n"
      "  --rate HZ     only the 50 or the 1000 Hz rate group\n"
      "  --no-fifo     do not try SCHED_FIFO\n"
      "  --no-mlockall do not try mlockall\n"
      "  --help        this text\n"
      "\n"
      "By default it runs four configurations (50 Hz and 1 kHz, idle and loaded), so it takes\n"
      "4 x seconds. In each, the executive's rate group and the peer run at the same time with "
      "the\n"
      "same scheduling (SCHED_FIFO priority and timer slack), so the comparison isolates the "
      "loop:\n"
      "  lateness   wake-up time minus the time the loop meant to wake (ours: the release; peer:\n"
      "             the end of its sleep_for), in microseconds\n"
      "  drift      mean lateness against the ideal schedule start + k * period over the last 1%%\n"
      "             of wake-ups minus that over the first 1%% (ours does not drift; the peer\n"
      "             accumulates its cycle and sleep overheads)\n");
}

bool parse(int argc, char** argv, Options* options) {
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--help" || arg == "-h") {
      print_help();
      std::exit(0);
    } else if (arg == "--seconds" && i + 1 < argc) {
      options->seconds = std::strtod(argv[++i], nullptr);
      if (!(options->seconds > 0.0))
        return false;
    } else if (arg == "--idle") {
      options->load = false;
      options->idle = true;
    } else if (arg == "--load") {
      options->idle = false;
      options->load = true;
    } else if (arg == "--rate" && i + 1 < argc) {
      const long hz = std::strtol(argv[++i], nullptr, 10);
      if (hz != 50 && hz != 1000)
        return false;
      options->rate50 = hz == 50;
      options->rate1k = hz == 1000;
    } else if (arg == "--no-fifo") {
      options->fifo = false;
    } else if (arg == "--no-mlockall") {
      options->mlock = false;
    } else {
      return false;
    }
  }
  return true;
}

// Lateness against the ideal schedule, kept at both ends of the run for the drift figure.
class DriftWindow {
 public:
  static constexpr std::size_t kCapacity = 4096;
  explicit DriftWindow(std::size_t window)
      : window_(std::clamp<std::size_t>(window, 5, kCapacity)) {}
  void record(Nanos lateness) {
    if (count_ < window_)
      first_sum_ += lateness;
    last_[count_ % window_] = lateness;
    ++count_;
  }
  double drift_us() const {
    if (count_ < 2 * window_)
      return 0.0;
    Nanos last_sum = 0;
    for (std::size_t i = 0; i < window_; ++i)
      last_sum += last_[i];
    const auto w = static_cast<double>(window_);
    return (static_cast<double>(last_sum) / w - static_cast<double>(first_sum_) / w) / 1e3;
  }

 private:
  std::size_t window_;
  std::array<Nanos, kCapacity> last_{};
  Nanos first_sum_ = 0;
  std::size_t count_ = 0;
};

// Our member: measures its own start against the release on the same monotonic time base.
class Probe final : public Periodic {
 public:
  explicit Probe(std::size_t window) : drift_(window) {}
  const char* name() const override { return "probe"; }
  void run_cycle(const CycleContext& context) override {
    drift_.record(steady_now() - context.now);
  }
  const DriftWindow& drift() const { return drift_; }

 private:
  DriftWindow drift_;
};

struct Row {
  std::uint64_t wakeups = 0;
  double p50 = 0, p99 = 0, p999 = 0, max = 0, drift = 0;
};

Row row_of(const LatencyHistogram& h, double drift_us) {
  Row row;
  row.wakeups = h.count();
  row.p50 = static_cast<double>(h.percentile(50)) / 1e3;
  row.p99 = static_cast<double>(h.percentile(99)) / 1e3;
  row.p999 = static_cast<double>(h.percentile(99.9)) / 1e3;
  row.max = static_cast<double>(h.max()) / 1e3;
  row.drift = drift_us;
  return row;
}

// The naive peer: work, then sleep one period relative to now.
struct Peer {
  LatencyHistogram lateness;
  DriftWindow drift;
  explicit Peer(std::size_t window) : drift(window) {}

  void run(Nanos start, Nanos period, const std::atomic<bool>& stop) {
    std::this_thread::sleep_for(std::chrono::nanoseconds(start - steady_now()));
    Nanos target = start;
    for (std::int64_t k = 0; !stop.load(std::memory_order_relaxed); ++k) {
      const Nanos woke = steady_now();
      lateness.record(woke - target);
      drift.record(woke - (start + k * period));
      target = steady_now() + period;
      std::this_thread::sleep_for(std::chrono::nanoseconds(period));
    }
  }
};

void burn(const std::atomic<bool>& stop) {
  volatile std::uint64_t x = 0;
  while (!stop.load(std::memory_order_relaxed))
    x = x + 1;
}

void pin_to_last_cpu(std::thread& t) {
  const long cpus = sysconf(_SC_NPROCESSORS_ONLN);
  if (cpus < 2)
    return;
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(static_cast<int>(cpus - 1), &set);
  pthread_setaffinity_np(t.native_handle(), sizeof(set), &set);
}

struct Result {
  Row ours, peer;
};

Result run_config(std::int64_t hz, bool load, const Options& options, std::string* notes) {
  const Nanos period = rcs::kNanosPerSecond / hz;
  const auto expected = static_cast<std::size_t>(options.seconds * static_cast<double>(hz));
  const std::size_t window = expected / 100;

  std::atomic<bool> stop_load{false};
  std::thread burner;
  if (load) {
    burner = std::thread(burn, std::cref(stop_load));
    pin_to_last_cpu(burner);
  }

  const RateGroupSpec table[] = {
      rcs::rate_group_hz(hz == 50 ? "ours50" : "ours1k", hz, 0, kPriority)};
  Executive exec(table);
  Probe probe(window);
  exec.add(0, probe);
  MonotonicClock clock;
  Executive::RealTimeOptions rt;
  rt.try_sched_fifo = options.fifo;
  rt.try_mlockall = options.mlock;
  rt.start_lead = 50 * rcs::kNanosPerMilli;
  std::string warnings;
  exec.start_real_time(clock, rt, &warnings);
  if (!warnings.empty() && notes->find(warnings) == std::string::npos)
    *notes += warnings + "\n";
  const bool fifo = options.fifo && warnings.find("SCHED_FIFO") == std::string::npos;

  // The peer gets the same scheduling as ours: only the loop differs.
  Peer peer(window);
  std::atomic<bool> stop_peer{false};
  std::thread peer_thread([&] {
    prctl(PR_SET_TIMERSLACK, 1UL, 0UL, 0UL, 0UL);
    peer.run(exec.start_time(), period, stop_peer);
  });
  if (fifo) {
    sched_param param{};
    param.sched_priority = kPriority;
    pthread_setschedparam(peer_thread.native_handle(), SCHED_FIFO, &param);
  }

  std::this_thread::sleep_for(std::chrono::duration<double>(options.seconds + 0.05));
  exec.request_stop();
  stop_peer.store(true);
  exec.join();
  peer_thread.join();
  stop_load.store(true);
  if (burner.joinable())
    burner.join();

  Result result;
  result.ours = row_of(exec.lateness(0), probe.drift().drift_us());
  result.peer = row_of(peer.lateness, peer.drift.drift_us());
  const auto stats = exec.group_stats(0);
  if (stats.slips > 0) {
    *notes += std::to_string(hz) + " Hz " + (load ? "load" : "idle") + ": ours slipped " +
              std::to_string(stats.slips) + " releases\n";
  }
  return result;
}

void print_row(const char* config, const char* loop, const Row& r) {
  std::printf("%-12s %-5s %9llu %9.1f %9.1f %9.1f %9.1f %12.1f\n", config, loop,
              static_cast<unsigned long long>(r.wakeups), r.p50, r.p99, r.p999, r.max, r.drift);
}

double ratio(double ours, double peer) {
  return peer > 0.0 ? ours / peer : 0.0;
}

}  // namespace

int main(int argc, char** argv) {
  Options options;
  if (!parse(argc, argv, &options)) {
    std::fprintf(stderr, "wakeup_latency: bad arguments (try --help)\n");
    return 2;
  }
  std::string notes;
  struct Run {
    std::int64_t hz;
    bool load;
    Result result;
    bool done;
  };
  std::array<Run, 4> runs{{{50, false, {}, false},
                           {1000, false, {}, false},
                           {50, true, {}, false},
                           {1000, true, {}, false}}};
  for (auto& run : runs) {
    if ((run.hz == 50 && !options.rate50) || (run.hz == 1000 && !options.rate1k))
      continue;
    if ((run.load && !options.load) || (!run.load && !options.idle))
      continue;
    std::fprintf(stderr, "running %lld Hz %s for %.1f s...\n", static_cast<long long>(run.hz),
                 run.load ? "with load" : "idle", options.seconds);
    run.result = run_config(run.hz, run.load, options, &notes);
    run.done = true;
  }

  std::printf("%-12s %-5s %9s %9s %9s %9s %9s %12s\n", "group", "loop", "wake-ups", "p50_us",
              "p99_us", "p99.9_us", "max_us", "drift_us");
  for (const auto& run : runs) {
    if (!run.done)
      continue;
    char config[32];
    std::snprintf(config, sizeof(config), "%s %s", run.hz == 50 ? "50Hz" : "1kHz",
                  run.load ? "load" : "idle");
    print_row(config, "ours", run.result.ours);
    print_row(config, "peer", run.result.peer);
  }
  if (!notes.empty())
    std::printf("\nnotes:\n%s", notes.c_str());
  std::printf("\n");
  // The headline ratios come from the idle 1 kHz run when it ran, else the loaded one.
  const Run* headline = runs[1].done ? &runs[1] : (runs[3].done ? &runs[3] : nullptr);
  if (headline != nullptr) {
    const Result& r = headline->result;
    std::printf("ratio wakeup_p99_1kHz = %.2f (ours/peer, lower is better)\n",
                ratio(r.ours.p99, r.peer.p99));
    std::printf("ratio drift_1kHz = %.2f (ours/peer, lower is better)\n",
                ratio(std::fabs(r.ours.drift), std::fabs(r.peer.drift)));
  }
  if (runs[1].done && runs[3].done) {
    const Result& r = runs[3].result;
    std::printf("ratio wakeup_p99_1kHz_load = %.2f (ours/peer, lower is better)\n",
                ratio(r.ours.p99, r.peer.p99));
    std::printf("ratio drift_1kHz_load = %.2f (ours/peer, lower is better)\n",
                ratio(std::fabs(r.ours.drift), std::fabs(r.peer.drift)));
  }
  return 0;
}
