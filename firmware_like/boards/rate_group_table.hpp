// The controller's rate groups as a table read from a file (DESIGN.md section 3; paper section 5:
// every module is a periodic process at its own rate): each group's rate, offset, SCHED_FIFO
// priority, CPU and the nodes it runs in order. The lockstep runner and the vehicle image read
// the same kind of file (config/controller/rate_groups.toml by default), so a vehicle can give
// each SP1 eye its own thread and CPU without touching code. Start-up only: may allocate.
#pragma once

#include <array>
#include <cstddef>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "firmware_like/rcs/config_file.hpp"
#include "firmware_like/rcs/executive.hpp"

namespace traverse::boards {

// Every node the controller board can run, by the name the table uses (and the node reports).
constexpr std::string_view kBoardNodeNames[] = {"comms",    "pose",     "spc",       "wm1",
                                                "follower", "sp1_left", "sp1_right", "sp2",
                                                "wm2",      "planner",  "supervisor"};

struct RateGroupRow {
  std::string name;
  std::vector<std::string> nodes;  // run in this order each cycle
};

class RateGroupTable {
 public:
  // Reads `path`. Refuses (file:line, key) an unknown key or node name, a node listed twice, a
  // rate outside 0.1..1000 Hz, an offset not below the period, a priority outside 1..99, a cpu
  // this machine does not have, more groups than the executive holds. A known node missing from
  // every group is refused too: a node that never runs would pass silently.
  bool load(const std::string& path, rcs::ConfigError& error);

  std::span<const rcs::RateGroupSpec> specs() const { return {specs_.data(), rows_.size()}; }
  const std::vector<RateGroupRow>& rows() const { return rows_; }

 private:
  std::vector<RateGroupRow> rows_;
  std::array<rcs::RateGroupSpec, rcs::Executive::kMaxGroups> specs_{};
};

}  // namespace traverse::boards
