#include "firmware_like/boards/demo/hierarchy_table.hpp"

#include <cstdio>
#include <ostream>

namespace traverse::boards {

void print_hierarchy_table(const rcs::HierarchyStatus& h, std::ostream& out) {
  char line[256];
  std::snprintf(line, sizeof line, "  %-12s %-6s %-14s %11s %10s %18s %7s %5s %5s\n", "node",
                "state", "health", "sent/echo", "heartbeat", "cycle mean/max us", "misses", "warn",
                "fatal");
  out << line;
  const std::uint32_t count = h.count < rcs::kMaxHierarchyNodes ? h.count : rcs::kMaxHierarchyNodes;
  for (std::uint32_t i = 0; i < count; ++i) {
    const rcs::HierarchyEntry& e = h.entries[i];
    char serials[32] = "-";
    if (i > 0)
      std::snprintf(serials, sizeof serials, "%u/%u", e.sent_serial, e.echo_serial);
    char timing[40];
    std::snprintf(timing, sizeof timing, "%.1f/%.1f", static_cast<double>(e.cycle_mean_ns) / 1e3,
                  static_cast<double>(e.cycle_max_ns) / 1e3);
    char name[rcs::kNodeNameLength];
    std::snprintf(name, sizeof name, "%s", e.name);  // bounded even if the sender forgot the zero
    std::snprintf(line, sizeof line, "  %-12s %-6s %-14s %11s %10llu %18s %7u %5u %5u\n", name,
                  rcs::to_string(e.state), rcs::to_string(e.health), serials,
                  static_cast<unsigned long long>(e.heartbeat), timing, e.deadline_misses,
                  e.warn_count, e.fatal_count);
    out << line;
  }
}

}  // namespace traverse::boards
