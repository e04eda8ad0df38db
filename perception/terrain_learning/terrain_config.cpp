#include "perception/terrain_learning/terrain_config.hpp"

#include <numbers>

namespace traverse::perception {

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

constexpr std::string_view kTopKeys[] = {"enabled", "cells", "models", "experience", "output"};
constexpr std::string_view kCellKeys[] = {"min_points", "purity", "max_turn_rate_deg_s",
                                          "min_speed_mps"};
constexpr std::string_view kModelKeys[] = {"match_distance", "model_weight_max",
                                           "weight_colour",  "weight_intensity",
                                           "weight_texture", "weight_contrast"};
constexpr std::string_view kExperienceKeys[] = {
    "footprint_length_m", "footprint_width_m", "min_travel_m",     "min_footprint_share",
    "drive_vote",         "bump_vote",         "experience_scale", "max_trust"};
constexpr std::string_view kOutputKeys[] = {"send_delta"};

// The params hold floats; the file's numbers are doubles.
bool optional_float(const rcs::ConfigTable& t, std::string_view key, double min, double max,
                    float& out, rcs::ConfigError& error) {
  double v = out;
  if (!t.optional_number(key, min, max, v, error))
    return false;
  out = static_cast<float>(v);
  return true;
}

bool read_cells(const rcs::ConfigTable& t, TerrainLearnerParams& p, rcs::ConfigError& error) {
  double turn = p.max_turn_rate_rad_s / kDeg;
  if (!t.check_keys(kCellKeys, error) ||
      !t.optional_integer<int>("min_points", 1, kTerrainMaxSamples, p.min_points, error) ||
      !t.optional_number("purity", 0.5, 1.0, p.purity, error) ||
      !t.optional_number("max_turn_rate_deg_s", 0.0, 360.0, turn, error) ||
      !t.optional_number("min_speed_mps", 0.0, 10.0, p.min_speed_mps, error))
    return false;
  if (p.purity <= 0.5) {
    error = t.error_at("purity", "must be above 0.5 (a majority)");
    return false;
  }
  p.max_turn_rate_rad_s = turn * kDeg;
  return true;
}

bool read_models(const rcs::ConfigTable& t, TerrainLearnerParams& p, rcs::ConfigError& error) {
  if (!t.check_keys(kModelKeys, error) ||
      !optional_float(t, "match_distance", 1e-6, 10.0, p.match_distance, error) ||
      !optional_float(t, "model_weight_max", 1.0, 1e6, p.model_weight_max, error) ||
      !optional_float(t, "weight_colour", 0.0, 100.0, p.weights.colour, error) ||
      !optional_float(t, "weight_intensity", 0.0, 100.0, p.weights.intensity, error) ||
      !optional_float(t, "weight_texture", 0.0, 100.0, p.weights.texture, error) ||
      !optional_float(t, "weight_contrast", 0.0, 100.0, p.weights.contrast, error))
    return false;
  return true;
}

bool read_experience(const rcs::ConfigTable& t, TerrainLearnerParams& p, rcs::ConfigError& error) {
  mapping::Footprint& f = p.footprint;
  if (!t.check_keys(kExperienceKeys, error) ||
      !t.optional_number("footprint_length_m", 0.1, 10.0, f.length_m, error) ||
      !t.optional_number("footprint_width_m", 0.1, 10.0, f.width_m, error) ||
      !t.optional_number("min_travel_m", 0.0, 10.0, f.min_travel_m, error) ||
      !t.optional_number("min_footprint_share", 0.01, 1.0, p.min_footprint_share, error) ||
      !optional_float(t, "drive_vote", 0.0, 1e4, p.drive_vote, error) ||
      !optional_float(t, "bump_vote", 0.0, 1e4, p.bump_vote, error) ||
      !optional_float(t, "experience_scale", 1e-3, 1e6, p.experience_scale, error) ||
      !optional_float(t, "max_trust", 0.0, 1.0, p.max_trust, error))
    return false;
  return true;
}

bool read_config(const rcs::ConfigTable& root, TerrainConfig& out, rcs::ConfigError& error) {
  TerrainConfig c = out;
  rcs::ConfigTable table;
  if (!root.check_keys(kTopKeys, error) || !root.optional_bool("enabled", c.enabled, error))
    return false;
  if (root.has("cells") &&
      (!root.required_table("cells", table, error) || !read_cells(table, c.params, error)))
    return false;
  if (root.has("models") &&
      (!root.required_table("models", table, error) || !read_models(table, c.params, error)))
    return false;
  if (root.has("experience") && (!root.required_table("experience", table, error) ||
                                 !read_experience(table, c.params, error)))
    return false;
  if (root.has("output") &&
      (!root.required_table("output", table, error) || !table.check_keys(kOutputKeys, error) ||
       !table.optional_integer<int>("send_delta", 1, 250, c.params.send_delta, error)))
    return false;
  if (const char* why = check_terrain_params(c.params); why != nullptr) {
    error = root.error_at("", why);
    return false;
  }
  out = c;
  return true;
}

}  // namespace

bool load_terrain_config(const std::string& path, TerrainConfig& out, rcs::ConfigError& error) {
  rcs::ConfigDocument document;
  return document.load_file(path, error) && read_config(document.root(), out, error);
}

bool parse_terrain_config(std::string_view text, const std::string& source_name, TerrainConfig& out,
                          rcs::ConfigError& error) {
  rcs::ConfigDocument document;
  return document.parse(text, source_name, error) && read_config(document.root(), out, error);
}

}  // namespace traverse::perception
