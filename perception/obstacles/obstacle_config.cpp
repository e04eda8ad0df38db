#include "perception/obstacles/obstacle_config.hpp"

namespace traverse::perception {

namespace {

constexpr std::string_view kTopKeys[] = {"labeler", "negative", "cells"};
constexpr std::string_view kLabelerKeys[] = {
    "contact_x_m",   "contact_z_m",        "max_ground_slope",
    "min_run_m",     "ground_tolerance_m", "disparity_sigma_px",
    "noise_sigmas",  "tolerance_per_m",    "short_obstacle_height_m",
    "cover_height_m"};
constexpr std::string_view kNegativeKeys[] = {
    "cell_size_m", "min_x_m", "max_x_m",         "half_width_m", "depth_m",  "max_gap_m",
    "min_hole_m",  "fill_m",  "shadow_height_m", "min_points",   "fill_low", "lateral"};
constexpr std::string_view kCellKeys[] = {
    "cell_size_m", "min_x_m",       "max_x_m",           "half_width_m",
    "min_points",  "negative_cost", "withdraw_negative", "holes_override_stereo"};

bool read_labeler(const rcs::ConfigTable& t, ObstacleParams& p, rcs::ConfigError& error) {
  if (!t.check_keys(kLabelerKeys, error) ||
      !t.optional_number("contact_x_m", -5.0, 5.0, p.contact_x_m, error) ||
      !t.optional_number("contact_z_m", -5.0, 5.0, p.contact_z_m, error) ||
      !t.optional_number("max_ground_slope", 0.01, 10.0, p.max_ground_slope, error) ||
      !t.optional_number("min_run_m", 0.001, 1.0, p.min_run_m, error) ||
      !t.optional_number("ground_tolerance_m", 0.0, 0.5, p.ground_tolerance_m, error) ||
      !t.optional_number("disparity_sigma_px", 0.0, 4.0, p.disparity_sigma_px, error) ||
      !t.optional_number("noise_sigmas", 0.0, 10.0, p.noise_sigmas, error) ||
      !t.optional_number("tolerance_per_m", 0.0, 0.1, p.tolerance_per_m, error) ||
      !t.optional_number("short_obstacle_height_m", 0.0, 1.0, p.short_obstacle_height_m, error) ||
      !t.optional_number("cover_height_m", 0.1, 10.0, p.cover_height_m, error)) {
    return false;
  }
  // Rules between fields, reported at the field a reader would change.
  if (p.short_obstacle_height_m < p.ground_tolerance_m) {
    error = t.error_at("short_obstacle_height_m", "must be at least ground_tolerance_m");
    return false;
  }
  if (p.cover_height_m <= p.short_obstacle_height_m) {
    error = t.error_at("cover_height_m", "must be above short_obstacle_height_m");
    return false;
  }
  return true;
}

bool read_negative(const rcs::ConfigTable& t, NegativeObstacleParams& p, rcs::ConfigError& error) {
  if (!t.check_keys(kNegativeKeys, error) ||
      !t.optional_number("cell_size_m", 0.01, 1.0, p.cell_size_m, error) ||
      !t.optional_number("min_x_m", -20.0, 50.0, p.min_x_m, error) ||
      !t.optional_number("max_x_m", -20.0, 50.0, p.max_x_m, error) ||
      !t.optional_number("half_width_m", 0.1, 50.0, p.half_width_m, error) ||
      !t.optional_number("depth_m", 0.01, 5.0, p.depth_m, error) ||
      !t.optional_number("max_gap_m", 0.0, 5.0, p.max_gap_m, error) ||
      !t.optional_number("min_hole_m", 0.0, 10.0, p.min_hole_m, error) ||
      !t.optional_number("fill_m", 0.0, 10.0, p.fill_m, error) ||
      !t.optional_bool("fill_low", p.fill_low, error) ||
      !t.optional_bool("lateral", p.lateral, error) ||
      !t.optional_number("shadow_height_m", 0.0, 10.0, p.shadow_height_m, error) ||
      !t.optional_integer<int>("min_points", 1, 1000, p.min_points, error)) {
    return false;
  }
  if (p.max_x_m <= p.min_x_m) {
    error = t.error_at("max_x_m", "must be above min_x_m");
    return false;
  }
  if (const char* why = check_negative_obstacle_params(p); why != nullptr) {
    error = t.error_at("cell_size_m", why);
    return false;
  }
  return true;
}

bool read_cells(const rcs::ConfigTable& t, CostCellParams& p, rcs::ConfigError& error) {
  int negative_cost = p.negative_cost;
  if (!t.check_keys(kCellKeys, error) ||
      !t.optional_number("cell_size_m", 0.05, 2.0, p.cell_size_m, error) ||
      !t.optional_number("min_x_m", -50.0, 100.0, p.min_x_m, error) ||
      !t.optional_number("max_x_m", -50.0, 100.0, p.max_x_m, error) ||
      !t.optional_number("half_width_m", 0.1, 100.0, p.half_width_m, error) ||
      !t.optional_integer<int>("min_points", 1, 10000, p.min_points, error) ||
      !t.optional_integer<int>("negative_cost", 0, 250, negative_cost, error) ||
      !t.optional_bool("withdraw_negative", p.withdraw_negative, error) ||
      !t.optional_bool("holes_override_stereo", p.holes_override_stereo, error)) {
    return false;
  }
  p.negative_cost = static_cast<std::uint8_t>(negative_cost);
  if (p.max_x_m <= p.min_x_m) {
    error = t.error_at("max_x_m", "must be above min_x_m");
    return false;
  }
  if (const char* why = check_cost_cell_params(p); why != nullptr) {
    error = t.error_at("cell_size_m", why);
    return false;
  }
  return true;
}

bool read_config(const rcs::ConfigTable& root, ObstacleConfig& out, rcs::ConfigError& error) {
  ObstacleConfig config = out;
  rcs::ConfigTable table;
  if (!root.check_keys(kTopKeys, error))
    return false;
  if (root.has("labeler") && (!root.required_table("labeler", table, error) ||
                              !read_labeler(table, config.labeler, error))) {
    return false;
  }
  if (root.has("negative") && (!root.required_table("negative", table, error) ||
                               !read_negative(table, config.negative, error))) {
    return false;
  }
  if (root.has("cells") &&
      (!root.required_table("cells", table, error) || !read_cells(table, config.cells, error))) {
    return false;
  }
  out = config;
  return true;
}

}  // namespace

bool load_obstacle_config(const std::string& path, ObstacleConfig& out, rcs::ConfigError& error) {
  rcs::ConfigDocument document;
  return document.load_file(path, error) && read_config(document.root(), out, error);
}

bool parse_obstacle_config(std::string_view text, const std::string& source_name,
                           ObstacleConfig& out, rcs::ConfigError& error) {
  rcs::ConfigDocument document;
  return document.parse(text, source_name, error) && read_config(document.root(), out, error);
}

}  // namespace traverse::perception
