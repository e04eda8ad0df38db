#include "perception/obstacles/obstacle_config.hpp"

namespace traverse::perception {

namespace {

constexpr rcs::Param<ObstacleParams> kLabelerParams[] = {
    rcs::param<&ObstacleParams::contact_x_m>(
        "contact_x_m", "m", -5.0, 5.0, "where the front wheels touch: the first ground point"),
    rcs::param<&ObstacleParams::contact_z_m>("contact_z_m", "m", -5.0, 5.0, "height of that point"),
    rcs::param<&ObstacleParams::max_ground_slope>("max_ground_slope", "", 0.01, 10.0,
                                                  "rise / run from the last ground point; steeper "
                                                  "is an obstacle"),
    rcs::param<&ObstacleParams::min_run_m>("min_run_m", "m", 0.001, 1.0,
                                           "shorter runs count as this"),
    rcs::param<&ObstacleParams::ground_tolerance_m>("ground_tolerance_m", "m", 0.0, 0.5,
                                                    "rises up to this are ground whatever the "
                                                    "slope..."),
    rcs::param<&ObstacleParams::disparity_sigma_px>("disparity_sigma_px", "px", 0.0, 4.0,
                                                    "the matcher's disparity error (1 sigma); 0: "
                                                    "off"),
    rcs::param<&ObstacleParams::noise_sigmas>("noise_sigmas", "", 0.0, 10.0,
                                              "...plus this many of its height errors..."),
    rcs::param<&ObstacleParams::tolerance_per_m>("tolerance_per_m", "m/m", 0.0, 0.1,
                                                 "...plus this per metre of range"),
    rcs::param<&ObstacleParams::short_obstacle_height_m>(
        "short_obstacle_height_m", "m", 0.0, 1.0, "steep but lower: SHORT_OBSTACLE (driven over)"),
    rcs::param<&ObstacleParams::cover_height_m>("cover_height_m", "m", 0.1, 10.0,
                                                "higher above the ground: COVER (driven under)"),
};

// Rules between fields, reported at the field a reader would change.
bool check_labeler(const ObstacleParams& p, const ObstacleConfig&, const rcs::ConfigTable& t,
                   rcs::ConfigError& error) {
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

constexpr rcs::Param<NegativeObstacleParams> kNegativeParams[] = {
    rcs::param<&NegativeObstacleParams::cell_size_m>("cell_size_m", "m", 0.01, 1.0,
                                                     "cells of the fine ground map"),
    rcs::param<&NegativeObstacleParams::min_x_m>("min_x_m", "m", -20.0, 50.0,
                                                 "window ahead: x from this..."),
    rcs::param<&NegativeObstacleParams::max_x_m>("max_x_m", "m", -20.0, 50.0, "...to this"),
    rcs::param<&NegativeObstacleParams::half_width_m>("half_width_m", "m", 0.1, 50.0,
                                                      "y in [-this, this)"),
    rcs::param<&NegativeObstacleParams::depth_m>("depth_m", "m", 0.01, 5.0,
                                                 "ground this much below the edge cell is a drop"),
    rcs::param<&NegativeObstacleParams::max_gap_m>("max_gap_m", "m", 0.0, 5.0,
                                                   "empty cells allowed between edge and low cell"),
    rcs::param<&NegativeObstacleParams::min_hole_m>("min_hole_m", "m", 0.0, 10.0,
                                                    "ground missing this long, then seen: a "
                                                    "hidden hole; 0: off"),
    rcs::param<&NegativeObstacleParams::fill_m>("fill_m", "m", 0.0, 10.0,
                                                "the hole is marked this far behind a border; 0: "
                                                "the edge only"),
    rcs::param<&NegativeObstacleParams::shadow_height_m>("shadow_height_m", "m", 0.0, 10.0,
                                                         "an obstacle this much above the edge "
                                                         "hides the hole; 0: no check"),
    rcs::param<&NegativeObstacleParams::min_points>("min_points", "", 1, 1000,
                                                    "points a cell needs to count as seen"),
    rcs::param<&NegativeObstacleParams::fill_low>("fill_low",
                                                  "cells up to the last one seen "
                                                  "below a drop's edge are borders "
                                                  "too"),
    rcs::param<&NegativeObstacleParams::lateral>("lateral",
                                                 "also scan each row sideways from the centre "
                                                 "line"),
};

bool check_negative(const NegativeObstacleParams& p, const ObstacleConfig&,
                    const rcs::ConfigTable& t, rcs::ConfigError& error) {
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

constexpr rcs::Param<CostCellParams> kCellParams[] = {
    rcs::param<&CostCellParams::cell_size_m>("cell_size_m", "m", 0.05, 2.0,
                                             "the cost cells sent to WM1 and WM2"),
    rcs::param<&CostCellParams::min_x_m>("min_x_m", "m", -50.0, 100.0,
                                         "window ahead: x from "
                                         "this..."),
    rcs::param<&CostCellParams::max_x_m>("max_x_m", "m", -50.0, 100.0, "...to this"),
    rcs::param<&CostCellParams::half_width_m>("half_width_m", "m", 0.1, 100.0,
                                              "y in [-this, this)"),
    rcs::param<&CostCellParams::min_points>("min_points", "", 1, 10000,
                                            "ground + obstacle points before a cell has a cost"),
    rcs::param<&CostCellParams::negative_cost>("negative_cost", "cost", 0, 250,
                                               "cost of a negative-obstacle border cell"),
    rcs::param<&CostCellParams::withdraw_negative>("withdraw_negative",
                                                   "ground without a border takes back earlier "
                                                   "borders"),
    rcs::param<&CostCellParams::holes_override_stereo>("holes_override_stereo",
                                                       "stereo's ground points inside this "
                                                       "frame's borders are not counted"),
};

bool check_cells(const CostCellParams& p, const ObstacleConfig&, const rcs::ConfigTable& t,
                 rcs::ConfigError& error) {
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

constexpr rcs::Section<ObstacleConfig> kObstacleParams[] = {
    rcs::section<&ObstacleConfig::labeler, check_labeler>("labeler", kLabelerParams),
    rcs::section<&ObstacleConfig::negative, check_negative>("negative", kNegativeParams),
    rcs::section<&ObstacleConfig::cells, check_cells>("cells", kCellParams),
};

}  // namespace

std::span<const rcs::Section<ObstacleConfig>> obstacle_params() {
  return kObstacleParams;
}

bool load_obstacle_config(const std::string& path, ObstacleConfig& out, rcs::ConfigError& error) {
  return rcs::load_params(path, obstacle_params(), out, error);
}

bool parse_obstacle_config(std::string_view text, const std::string& source_name,
                           ObstacleConfig& out, rcs::ConfigError& error) {
  return rcs::parse_params(text, source_name, obstacle_params(), out, error);
}

}  // namespace traverse::perception
