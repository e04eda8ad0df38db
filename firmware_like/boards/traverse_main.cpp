// `traverse`: the one program, with a subcommand per job. Today: `demo` (the demo controller)
// and `watch` (another process attaching to its shared-memory channels).
#include <CLI/CLI.hpp>

#include <atomic>
#include <csignal>
#include <iostream>

#include "firmware_like/boards/demo_command.hpp"

namespace {

std::atomic<bool> g_stop{false};
static_assert(std::atomic<bool>::is_always_lock_free, "the signal handler needs a lock-free flag");

extern "C" void on_stop_signal(int) {
  g_stop.store(true);
}

void install_stop_handlers() {
  struct sigaction action = {};
  action.sa_handler = on_stop_signal;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}

}  // namespace

int main(int argc, char** argv) {
  using traverse::boards::DemoCommandOptions;
  using traverse::boards::WatchCommandOptions;

  CLI::App app{"Traverse: a 4D/RCS controller for small off-road robots"};
  app.require_subcommand(1);

  DemoCommandOptions demo;
  CLI::App* demo_cmd = app.add_subcommand(
      "demo",
      "Run the demo controller: a supervisor and modules at 50, 10 and 5 Hz over local and "
      "shared-memory channels; prints the live hierarchy and a timing summary. Stops on "
      "Ctrl-C / SIGTERM.");
  demo_cmd->add_option("--config", demo.config, "Channel placement file (TOML)")->required();
  demo_cmd->add_option("--seconds", demo.seconds, "How long to run")->capture_default_str();
  demo_cmd->add_flag("--lockstep", demo.lockstep,
                     "Virtual clock, one thread, bit-for-bit repeatable");
  demo_cmd->add_flag("--no-rt", demo.no_rt, "Do not try SCHED_FIFO and mlockall");
  demo_cmd->add_flag("--quiet", demo.quiet, "Only the summary, no live hierarchy");
  demo_cmd->add_option("--instance", demo.instance,
                       "Suffix for shared-memory segment names, to run several side by side");

  WatchCommandOptions watch;
  CLI::App* watch_cmd = app.add_subcommand(
      "watch", "Attach to a running demo's shared-memory hierarchy channel and print it");
  watch_cmd->add_option("--config", watch.config, "The demo's channel placement file")->required();
  watch_cmd->add_option("--seconds", watch.seconds, "How long to watch")->capture_default_str();
  watch_cmd->add_option("--channel", watch.channel, "Name of the hierarchy channel")
      ->capture_default_str();
  watch_cmd->add_option("--instance", watch.instance, "The demo's --instance");

  CLI11_PARSE(app, argc, argv);
  install_stop_handlers();

  if (*demo_cmd)
    return traverse::boards::run_demo_command(demo, g_stop, std::cout, std::cerr);
  if (*watch_cmd)
    return traverse::boards::run_watch_command(watch, g_stop, std::cout, std::cerr);
  return 2;
}
