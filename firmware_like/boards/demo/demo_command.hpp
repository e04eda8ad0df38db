// The `traverse demo` and `traverse watch` subcommands as plain functions, so tests can run them
// in-process and check their exit codes and messages.
#pragma once

#include <atomic>
#include <iosfwd>
#include <string>

namespace traverse::boards {

struct DemoCommandOptions {
  std::string config;     // channel placement file
  std::string instance;   // appended to shm segment names (".name"), empty for none
  double seconds = 10.0;  // how long to run (wall or virtual time)
  bool lockstep = false;  // virtual clock, one thread, repeatable
  bool no_rt = false;     // do not try SCHED_FIFO / mlockall
  bool quiet = false;     // no live hierarchy, only the summary
};

// Exit codes: 0 ok, 1 start-up error (message on err), 3 fault seen by the supervisor.
int run_demo_command(const DemoCommandOptions& options, const std::atomic<bool>& stop,
                     std::ostream& out, std::ostream& err);

struct WatchCommandOptions {
  std::string config;
  std::string instance;
  double seconds = 5.0;
  std::string channel = "hierarchy";  // a HierarchyStatus channel in shared memory
};

// Attaches to a running demo's shared-memory channels from another process and prints the
// hierarchy once a second. Exit codes: 0 ok, 1 cannot attach (message on err).
int run_watch_command(const WatchCommandOptions& options, const std::atomic<bool>& stop,
                      std::ostream& out, std::ostream& err);

}  // namespace traverse::boards
