#include "perception/contact/contact_config.hpp"

#include <numbers>

namespace traverse::perception {

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

constexpr std::string_view kTopKeys[] = {"footprint", "bumper", "infrared", "slip", "resistance"};
constexpr std::string_view kFootprintKeys[] = {"front_x_m", "rear_x_m", "width_m", "cell_size_m"};
constexpr std::string_view kBumperKeys[] = {"width_m", "depth_m"};
constexpr std::string_view kInfraredKeys[] = {"cost", "left", "right"};
constexpr std::string_view kMountKeys[] = {"x_m", "y_m", "yaw_deg", "min_range_m", "max_range_m"};
constexpr std::string_view kSlipKeys[] = {"on_ratio", "off_ratio", "min_wheel_speed_mps", "cost"};
constexpr std::string_view kResistanceKeys[] = {"current_on_a",  "current_off_a",  "on_speed_mps",
                                                "off_speed_mps", "hill_pitch_deg", "hill_cost",
                                                "push_cost"};

bool read_cost(const rcs::ConfigTable& t, std::string_view key, std::uint8_t& out,
               rcs::ConfigError& error) {
  int value = out;
  if (!t.optional_integer<int>(key, 0, 250, value, error))
    return false;
  out = static_cast<std::uint8_t>(value);
  return true;
}

bool read_footprint(const rcs::ConfigTable& t, ContactParams& p, rcs::ConfigError& error) {
  if (!t.check_keys(kFootprintKeys, error) ||
      !t.required_number("front_x_m", -5.0, 5.0, p.front_x_m, error) ||
      !t.required_number("rear_x_m", -5.0, 5.0, p.rear_x_m, error) ||
      !t.required_number("width_m", 0.1, 5.0, p.width_m, error) ||
      !t.optional_number("cell_size_m", 0.05, 1.0, p.cell_size_m, error)) {
    return false;
  }
  if (p.front_x_m <= p.rear_x_m) {
    error = t.error_at("front_x_m", "must be ahead of rear_x_m");
    return false;
  }
  return true;
}

bool read_mount(const rcs::ConfigTable& t, InfraredMount& m, rcs::ConfigError& error) {
  double yaw = m.yaw_rad / kDeg;
  if (!t.check_keys(kMountKeys, error) || !t.required_number("x_m", -5.0, 5.0, m.x_m, error) ||
      !t.required_number("y_m", -5.0, 5.0, m.y_m, error) ||
      !t.required_number("yaw_deg", -180.0, 180.0, yaw, error) ||
      !t.optional_number("min_range_m", 0.0, 20.0, m.min_range_m, error) ||
      !t.optional_number("max_range_m", 0.0, 20.0, m.max_range_m, error)) {
    return false;
  }
  if (m.max_range_m <= m.min_range_m) {
    error = t.error_at("max_range_m", "must be above min_range_m");
    return false;
  }
  m.yaw_rad = yaw * kDeg;
  return true;
}

bool read_infrared(const rcs::ConfigTable& t, ContactParams& p, rcs::ConfigError& error) {
  rcs::ConfigTable sub;
  if (!t.check_keys(kInfraredKeys, error) || !read_cost(t, "cost", p.infrared_cost, error))
    return false;
  if (t.has("left") &&
      (!t.required_table("left", sub, error) || !read_mount(sub, p.infrared_left, error))) {
    return false;
  }
  if (t.has("right") &&
      (!t.required_table("right", sub, error) || !read_mount(sub, p.infrared_right, error))) {
    return false;
  }
  return true;
}

bool read_slip(const rcs::ConfigTable& t, ContactParams& p, rcs::ConfigError& error) {
  if (!t.check_keys(kSlipKeys, error) ||
      !t.optional_number("on_ratio", 0.0, 1.0, p.slip_on_ratio, error) ||
      !t.optional_number("off_ratio", 0.0, 1.0, p.slip_off_ratio, error) ||
      !t.optional_number("min_wheel_speed_mps", 0.01, 10.0, p.slip_min_wheel_speed_mps, error) ||
      !read_cost(t, "cost", p.slip_cost, error)) {
    return false;
  }
  if (p.slip_off_ratio >= p.slip_on_ratio) {
    error = t.error_at("off_ratio", "must be below on_ratio");
    return false;
  }
  return true;
}

bool read_resistance(const rcs::ConfigTable& t, ContactParams& p, rcs::ConfigError& error) {
  double pitch = p.hill_pitch_rad / kDeg;
  if (!t.check_keys(kResistanceKeys, error) ||
      !t.optional_number("current_on_a", 0.0, 200.0, p.current_on_a, error) ||
      !t.optional_number("current_off_a", 0.0, 200.0, p.current_off_a, error) ||
      !t.optional_number("on_speed_mps", 0.0, 10.0, p.resist_on_speed_mps, error) ||
      !t.optional_number("off_speed_mps", 0.0, 10.0, p.resist_off_speed_mps, error) ||
      !t.optional_number("hill_pitch_deg", 0.0, 60.0, pitch, error) ||
      !read_cost(t, "hill_cost", p.hill_cost, error) ||
      !read_cost(t, "push_cost", p.push_cost, error)) {
    return false;
  }
  if (p.current_off_a >= p.current_on_a) {
    error = t.error_at("current_off_a", "must be below current_on_a");
    return false;
  }
  if (p.resist_on_speed_mps >= p.resist_off_speed_mps) {
    error = t.error_at("on_speed_mps", "must be below off_speed_mps");
    return false;
  }
  p.hill_pitch_rad = pitch * kDeg;
  return true;
}

bool read_config(const rcs::ConfigTable& root, ContactParams& out, rcs::ConfigError& error) {
  ContactParams config = out;
  rcs::ConfigTable table;
  if (!root.check_keys(kTopKeys, error))
    return false;
  if (root.has("footprint") &&
      (!root.required_table("footprint", table, error) || !read_footprint(table, config, error))) {
    return false;
  }
  if (root.has("bumper") &&
      (!root.required_table("bumper", table, error) || !table.check_keys(kBumperKeys, error) ||
       !table.optional_number("width_m", 0.05, 5.0, config.bumper_width_m, error) ||
       !table.optional_number("depth_m", 0.05, 2.0, config.bumper_depth_m, error))) {
    return false;
  }
  if (root.has("infrared") &&
      (!root.required_table("infrared", table, error) || !read_infrared(table, config, error))) {
    return false;
  }
  if (root.has("slip") &&
      (!root.required_table("slip", table, error) || !read_slip(table, config, error))) {
    return false;
  }
  if (root.has("resistance") && (!root.required_table("resistance", table, error) ||
                                 !read_resistance(table, config, error))) {
    return false;
  }
  out = config;
  return true;
}

}  // namespace

bool load_contact_config(const std::string& path, ContactParams& out, rcs::ConfigError& error) {
  rcs::ConfigDocument document;
  return document.load_file(path, error) && read_config(document.root(), out, error);
}

bool parse_contact_config(std::string_view text, const std::string& source_name, ContactParams& out,
                          rcs::ConfigError& error) {
  rcs::ConfigDocument document;
  return document.parse(text, source_name, error) && read_config(document.root(), out, error);
}

}  // namespace traverse::perception
