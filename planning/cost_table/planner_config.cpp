#include "planning/cost_table/planner_config.hpp"

namespace traverse::planning::cost_table {

namespace {

constexpr std::string_view kTopKeys[] = {"cost_table", "heading_bias"};
constexpr std::string_view kTableKeys[] = {"cost_scale", "unknown_cost", "blocked_cost",
                                           "near_blocked_cost", "unblock_if_no_path"};
constexpr std::string_view kBiasKeys[] = {"radius_cells", "ahead_half_angle_deg", "ahead_scale",
                                          "behind_half_angle_deg", "behind_scale"};

bool read_table(const rcs::ConfigTable& t, CostTableConfig& c, rcs::ConfigError& error) {
  // Below 1 the whole traversable range would span more than 250x, drowning distance entirely.
  return t.check_keys(kTableKeys, error) &&
         t.optional_number("cost_scale", 1.0, 10'000.0, c.cost_scale, error) &&
         t.optional_integer<mapping::Cost>("unknown_cost", 0, mapping::kCostMaxTraversable,
                                           c.unknown_cost, error) &&
         t.optional_integer<int>("blocked_cost", 1, mapping::kCostMaxTraversable + 1,
                                 c.blocked_cost, error) &&
         t.optional_integer<mapping::Cost>("near_blocked_cost", 0, mapping::kCostMaxTraversable,
                                           c.near_blocked_cost, error) &&
         t.optional_bool("unblock_if_no_path", c.unblock_if_no_path, error);
}

bool read_bias(const rcs::ConfigTable& t, CostTableConfig& c, rcs::ConfigError& error) {
  if (!t.check_keys(kBiasKeys, error) ||
      !t.optional_integer<int>("radius_cells", 0, 100, c.bias_radius_cells, error) ||
      !t.optional_number("ahead_half_angle_deg", 0.0, 90.0, c.ahead_half_angle_deg, error) ||
      !t.optional_number("ahead_scale", 0.1, 1.0, c.ahead_scale, error) ||
      !t.optional_number("behind_half_angle_deg", 0.0, 90.0, c.behind_half_angle_deg, error) ||
      !t.optional_number("behind_scale", 1.0, 10.0, c.behind_scale, error)) {
    return false;
  }
  return true;
}

bool read_config(const rcs::ConfigTable& root, CostTableConfig& out, rcs::ConfigError& error) {
  CostTableConfig config = out;
  rcs::ConfigTable table;
  if (!root.check_keys(kTopKeys, error))
    return false;
  if (root.has("cost_table") &&
      (!root.required_table("cost_table", table, error) || !read_table(table, config, error))) {
    return false;
  }
  if (root.has("heading_bias") &&
      (!root.required_table("heading_bias", table, error) || !read_bias(table, config, error))) {
    return false;
  }
  out = config;
  return true;
}

}  // namespace

bool load_planner_config(const std::string& path, CostTableConfig& out, rcs::ConfigError& error) {
  rcs::ConfigDocument document;
  return document.load_file(path, error) && read_config(document.root(), out, error);
}

bool parse_planner_config(std::string_view text, const std::string& source_name,
                          CostTableConfig& out, rcs::ConfigError& error) {
  rcs::ConfigDocument document;
  return document.parse(text, source_name, error) && read_config(document.root(), out, error);
}

}  // namespace traverse::planning::cost_table
