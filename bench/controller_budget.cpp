// The vehicle image's timing budget (issue 26, DESIGN.md section 3: bounded cycle times; paper
// section 5): every node's compute time per cycle, measured by the executive's histograms on the
// thread's CPU clock over a lockstep run of a course, so neither the simulator's rendering (done
// between cycles, outside every node) nor other processes on the host count. Pairs are rendered
// by the simulator first and handed over whole, as recorded frames would be, and rectified on
// the board from the eyes' calibration files, as the vehicle image does. Grouped by the
// vehicle's rate-group table: per group the p99 cycle against its period, per CPU the load
// (pinned groups on their CPU, the rest shared), and the camera rate per eye that fits with the
// other groups' share and a headroom left. Printed as ratios: budget used / budget there.
//
//   controller_budget [--course NAME] [--seconds S] [--sizes 256x192,512x384] [--headroom F]
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <vector>

#include "firmware_like/boards/rate_group_table.hpp"
#include "sim/runner/closed_loop.hpp"

namespace {

using traverse::runner::NodeTiming;

struct Options {
  std::string course = "open_field";
  double seconds = 40.0;
  std::vector<std::pair<int, int>> sizes = {{256, 192}, {512, 384}};
  double headroom = 0.3;  // of each core left free: interrupts, the drivers' threads, the saver
  std::string rate_groups =
      std::string(TRAVERSE_SOURCE_DIR) + "/config/controller/rate_groups_vehicle.toml";
};

bool parse(int argc, char** argv, Options& o) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h")
      return false;
    if (i + 1 >= argc)
      return false;
    const std::string v = argv[++i];
    if (a == "--course") {
      o.course = v;
    } else if (a == "--seconds") {
      o.seconds = std::atof(v.c_str());
    } else if (a == "--headroom") {
      o.headroom = std::atof(v.c_str());
    } else if (a == "--rate-groups") {
      o.rate_groups = v;
    } else if (a == "--sizes") {
      o.sizes.clear();
      std::size_t at = 0;
      while (at < v.size()) {
        const std::size_t comma = v.find(',', at);
        const std::string one =
            v.substr(at, comma == std::string::npos ? std::string::npos : comma - at);
        int w = 0, h = 0;
        if (std::sscanf(one.c_str(), "%dx%d", &w, &h) != 2)
          return false;
        o.sizes.emplace_back(w, h);
        at = comma == std::string::npos ? v.size() : comma + 1;
      }
    } else {
      return false;
    }
  }
  return !o.sizes.empty() && o.seconds > 0.0;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  if (!parse(argc, argv, o)) {
    std::printf(
        "usage: controller_budget [--course NAME] [--seconds S] [--sizes WxH,WxH] [--headroom F]\n"
        "                         [--rate-groups FILE]\n"
        "The controller's compute per rate group (lockstep, thread CPU time, rendering excluded)\n"
        "and the camera rate per eye that fits a two-core board with the other groups' share and\n"
        "F of each core left free (default 0.3).\n");
    return argc > 1 && std::string(argv[1]) != "--help" && std::string(argv[1]) != "-h" ? 2 : 0;
  }
  traverse::boards::RateGroupTable table;
  traverse::rcs::ConfigError config_error;
  if (!table.load(o.rate_groups, config_error)) {
    std::fprintf(stderr, "controller_budget: %s\n", config_error.to_string().c_str());
    return 1;
  }
  for (const auto& [width, height] : o.sizes) {
    traverse::runner::ClosedLoopOptions loop;
    loop.config_dir = std::string(TRAVERSE_SOURCE_DIR) + "/config";
    loop.course = o.course;
    loop.image_width = width;
    loop.image_height = height;
    loop.max_sim_s = o.seconds;
    loop.rate_groups = o.rate_groups;
    loop.rectify_on_board = true;
    loop.learning.state_dir = "/tmp/traverse_controller_budget";
    traverse::runner::RunResult result;
    std::string error;
    std::fprintf(stderr, "controller_budget: %s at %dx%d for %.0f s of simulated time...\n",
                 o.course.c_str(), width, height, o.seconds);
    if (!traverse::runner::run_closed_loop(loop, result, error)) {
      std::fprintf(stderr, "controller_budget: %s\n", error.c_str());
      return 1;
    }
    std::printf("\n%dx%d, %s, %.0f s (%s):\n", width, height, o.course.c_str(), result.time_s,
                result.end_reason.c_str());
    std::printf("  %-12s %-10s %5s %8s %8s %8s %8s\n", "node", "group", "hz", "mean_us", "p50_us",
                "p99_us", "max_us");
    std::map<std::string, double> group_p99_us, group_load;  // load: CPU seconds per second
    std::map<std::string, double> group_hz;
    double sp1_p99_us = 0.0, sp1_mean_us = 0.0;
    for (const NodeTiming& t : result.node_timing) {
      std::printf("  %-12s %-10s %5.0f %8.0f %8.0f %8.0f %8.0f\n", t.node.c_str(), t.group.c_str(),
                  t.hz, t.mean_us, t.p50_us, t.p99_us, t.max_us);
      group_p99_us[t.group] += t.p99_us;
      group_load[t.group] += t.mean_us * 1e-6 * t.hz;
      group_hz[t.group] = t.hz;
      if (t.node.rfind("sp1_", 0) == 0) {
        sp1_p99_us = std::max(sp1_p99_us, t.p99_us);
        sp1_mean_us = std::max(sp1_mean_us, t.mean_us);
      }
    }
    std::printf("  %-12s %8s %10s %12s %8s\n", "group", "hz", "p99_us", "ratio p99/T", "cpu");
    double pinned[2] = {0.0, 0.0}, shared = 0.0;
    for (std::size_t g = 0; g < table.rows().size(); ++g) {
      const std::string& name = table.rows()[g].name;
      if (group_hz.count(name) == 0)
        continue;
      const double period_us = 1e6 / group_hz[name];
      const int cpu = table.specs()[g].cpu;
      std::printf("  %-12s %8.1f %10.0f %12.3f %8s\n", name.c_str(), group_hz[name],
                  group_p99_us[name], group_p99_us[name] / period_us,
                  cpu < 0 ? "any" : std::to_string(cpu).c_str());
      const bool is_sp1 = name.rfind("sp1_", 0) == 0;
      if (cpu >= 0 && cpu < 2 && !is_sp1)
        pinned[cpu] += group_load[name];
      else if (!is_sp1)
        shared += group_load[name];
    }
    // Each eye's SP1 alone on its core with half the shared load: the rate r that keeps
    // r * sp1_p99 + other <= 1 - headroom (p99, not the mean: a frame must fit when it is hard).
    const double other = shared / 2.0 + std::max(pinned[0], pinned[1]);
    const double rate = (1.0 - o.headroom - other) / (sp1_p99_us * 1e-6);
    std::printf("  load besides SP1: %.3f of a core each (shared groups split over both)\n", other);
    std::printf("  ratio sp1_at_5hz_per_core = %.3f (p99 %.1f ms a pair)\n",
                5.0 * sp1_p99_us * 1e-6, sp1_p99_us / 1e3);
    std::printf("  camera rate that fits at %dx%d: %.1f Hz per eye (%.0f %% headroom, p99)\n",
                width, height, rate, o.headroom * 100.0);
  }
  return 0;
}
