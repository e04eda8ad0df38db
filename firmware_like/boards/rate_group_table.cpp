#include "firmware_like/boards/rate_group_table.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>

namespace traverse::boards {

bool RateGroupTable::load(const std::string& path, rcs::ConfigError& error) {
  rows_.clear();
  rcs::ConfigDocument doc;
  if (!doc.load_file(path, error))
    return false;
  const rcs::ConfigTable root = doc.root();
  constexpr std::string_view kRootKeys[] = {"group"};
  if (!root.check_keys(kRootKeys, error))
    return false;
  std::vector<rcs::ConfigTable> groups;
  if (!root.table_array("group", groups, error))
    return false;
  if (groups.empty() || groups.size() > rcs::Executive::kMaxGroups) {
    error =
        root.error_at("group", "needs 1 to " + std::to_string(rcs::Executive::kMaxGroups) +
                                   " [[group]] tables (got " + std::to_string(groups.size()) + ")");
    return false;
  }
  const long cpus = ::sysconf(_SC_NPROCESSORS_CONF);
  std::vector<std::string_view> placed;
  std::vector<rcs::RateGroupSpec> timing;
  for (std::size_t i = 0; i < groups.size(); ++i) {
    const rcs::ConfigTable& g = groups[i];
    constexpr std::string_view kKeys[] = {"name", "hz", "offset_ms", "priority", "cpu", "nodes"};
    RateGroupRow row;
    double hz = 0.0;
    double offset_ms = 0.0;
    int priority = 0;
    int cpu = -1;
    if (!g.check_keys(kKeys, error) || !g.required_string("name", row.name, error) ||
        !g.required_number("hz", 0.1, 1000.0, hz, error) ||
        !g.optional_number("offset_ms", 0.0, 10000.0, offset_ms, error) ||
        !g.required_integer<int>("priority", 1, 99, priority, error) ||
        !g.optional_integer<int>("cpu", -1, static_cast<int>(std::max(cpus, 1L)) - 1, cpu, error) ||
        !g.string_array("nodes", true, row.nodes, error))
      return false;
    if (row.name.empty() || row.name.size() > 15) {
      // The kernel's thread-name limit: the name shows in top and ps per thread.
      error = g.error_at("name", "must be 1 to 15 characters");
      return false;
    }
    // Whole rates are exact as 1 s / hz (the executive's divisor form: 3 Hz has no whole number
    // of ns per cycle); other rates round their period to the nearest ns.
    const bool whole = hz == std::floor(hz);
    rcs::RateGroupSpec spec = rcs::rate_group_hz("", 1, 0, priority);
    spec.period = whole ? rcs::kNanosPerSecond : static_cast<rcs::Nanos>(std::llround(1e9 / hz));
    spec.period_divisor = whole ? static_cast<std::int64_t>(hz) : 1;
    spec.offset = static_cast<rcs::Nanos>(std::llround(offset_ms * 1e6));
    spec.cpu = cpu;
    if (spec.offset >= static_cast<rcs::Nanos>(std::llround(1e9 / hz))) {
      error = g.error_at("offset_ms", "must be below the group's period");
      return false;
    }
    if (row.nodes.empty() || row.nodes.size() > rcs::Executive::kMaxMembersPerGroup) {
      error =
          g.error_at("nodes", "needs 1 to " + std::to_string(rcs::Executive::kMaxMembersPerGroup) +
                                  " node names");
      return false;
    }
    for (const std::string& node : row.nodes) {
      if (std::find(std::begin(kBoardNodeNames), std::end(kBoardNodeNames), node) ==
          std::end(kBoardNodeNames)) {
        std::string known;
        for (std::string_view n : kBoardNodeNames)
          known += (known.empty() ? "" : ", ") + std::string(n);
        error = g.error_at("nodes", "unknown node '" + node + "' (known: " + known + ")");
        return false;
      }
      if (std::find(placed.begin(), placed.end(), node) != placed.end()) {
        error = g.error_at("nodes", "node '" + node + "' is in more than one place");
        return false;
      }
      placed.push_back(
          kBoardNodeNames[std::find(std::begin(kBoardNodeNames), std::end(kBoardNodeNames), node) -
                          std::begin(kBoardNodeNames)]);
    }
    rows_.push_back(std::move(row));
    timing.push_back(spec);
  }
  for (std::string_view node : kBoardNodeNames) {
    if (std::find(placed.begin(), placed.end(), node) == placed.end()) {
      error = root.error_at("group", "node '" + std::string(node) + "' is in no group");
      return false;
    }
  }
  // Names last: specs_ points into rows_, which no longer moves.
  for (std::size_t i = 0; i < rows_.size(); ++i) {
    rcs::RateGroupSpec& spec = specs_[i];
    spec = timing[i];
    spec.name = rows_[i].name.c_str();
  }
  return true;
}

}  // namespace traverse::boards
