#include "planning/mission/supervisor_config.hpp"

namespace traverse::planning::supervisor {

namespace {

constexpr std::string_view kTopKeys[] = {"stuck", "health", "maps"};
constexpr std::string_view kStuckKeys[] = {"window_s", "min_progress_m", "min_travel_m"};
constexpr std::string_view kHealthKeys[] = {"gps_stale_s", "module_stale_s"};
constexpr std::string_view kMapKeys[] = {"clear_at_start", "save_on_failure"};

bool read_config(const rcs::ConfigTable& root, SupervisorConfig& out, rcs::ConfigError& error) {
  SupervisorConfig c = out;
  rcs::ConfigTable t;
  if (!root.check_keys(kTopKeys, error))
    return false;
  if (root.has("stuck") &&
      (!root.required_table("stuck", t, error) || !t.check_keys(kStuckKeys, error) ||
       !t.optional_number("window_s", 1.0, 3600.0, c.stuck_window_s, error) ||
       !t.optional_number("min_progress_m", 0.0, 100.0, c.stuck_min_progress_m, error) ||
       !t.optional_number("min_travel_m", 0.0, 1000.0, c.stuck_min_travel_m, error))) {
    return false;
  }
  // At least one 1 Hz supervisor cycle, or every missed message would count.
  if (root.has("health") &&
      (!root.required_table("health", t, error) || !t.check_keys(kHealthKeys, error) ||
       !t.optional_number("gps_stale_s", 0.5, 600.0, c.gps_stale_s, error) ||
       !t.optional_number("module_stale_s", 1.0, 600.0, c.module_stale_s, error))) {
    return false;
  }
  if (root.has("maps") &&
      (!root.required_table("maps", t, error) || !t.check_keys(kMapKeys, error) ||
       !t.optional_bool("clear_at_start", c.clear_maps_at_start, error) ||
       !t.optional_bool("save_on_failure", c.save_maps_on_failure, error))) {
    return false;
  }
  out = c;
  return true;
}

}  // namespace

bool load_supervisor_config(const std::string& path, SupervisorConfig& out,
                            rcs::ConfigError& error) {
  rcs::ConfigDocument document;
  return document.load_file(path, error) && read_config(document.root(), out, error);
}

bool parse_supervisor_config(std::string_view text, const std::string& source_name,
                             SupervisorConfig& out, rcs::ConfigError& error) {
  rcs::ConfigDocument document;
  return document.parse(text, source_name, error) && read_config(document.root(), out, error);
}

}  // namespace traverse::planning::supervisor
