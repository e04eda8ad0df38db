#include "perception/terrain_learning/terrain_config.hpp"

#include "perception/config_rows.hpp"

namespace traverse::perception {

namespace {

namespace rows = config_rows;
using Params = TerrainLearnerParams;

constexpr rcs::Param<TerrainConfig> kTopParams[] = {
    rcs::param<&TerrainConfig::enabled>("enabled", "false: the controller runs without SP2"),
};

constexpr rcs::Param<Params> kCellParams[] = {
    rcs::param<&Params::min_points>("min_points", "", 1, kTerrainMaxSamples,
                                    "labelled points (and colour samples) before a cell counts"),
    rcs::param<&Params::purity>("purity", "", 0.5, 1.0,
                                "share of one label for a cell to be an example; above 0.5"),
    rows::scaled<rows::kRadPerDeg, &Params::max_turn_rate_rad_s>(
        "max_turn_rate_deg_s", "deg/s", 0.0, 360.0, "no learning while turning faster..."),
    rcs::param<&Params::min_speed_mps>("min_speed_mps", "m/s", 0.0, 10.0, "...or moving slower"),
};

bool check_cells(const Params& p, const TerrainConfig&, const rcs::ConfigTable& t,
                 rcs::ConfigError& error) {
  if (p.purity <= 0.5) {
    error = t.error_at("purity", "must be above 0.5 (a majority)");
    return false;
  }
  return true;
}

constexpr rcs::Param<Params> kModelParams[] = {
    rcs::param<&Params::match_distance>("match_distance", "", 1e-6, 10.0,
                                        "an example nearer than this to a model joins it"),
    rcs::param<&Params::model_weight_max>("model_weight_max", "", 1.0, 1e6,
                                          "a model follows its newest examples with at least "
                                          "1/this"),
    rows::nested<&Params::weights, &FeatureWeights::colour>("weight_colour", "", 0.0, 100.0,
                                                            "each of R/G, R/B, G/B"),
    rows::nested<&Params::weights, &FeatureWeights::intensity>("weight_intensity", "", 0.0, 100.0,
                                                               "the intensity histogram"),
    rows::nested<&Params::weights, &FeatureWeights::texture>("weight_texture", "", 0.0, 100.0,
                                                             "the texture histogram"),
    rows::nested<&Params::weights, &FeatureWeights::contrast>("weight_contrast", "", 0.0, 100.0,
                                                              "the contrast"),
};

constexpr rcs::Param<Params> kExperienceParams[] = {
    rows::nested<&Params::footprint, &mapping::Footprint::length_m>(
        "footprint_length_m", "m", 0.1, 10.0, "the footprint that drives over models"),
    rows::nested<&Params::footprint, &mapping::Footprint::width_m>("footprint_width_m", "m", 0.1,
                                                                   10.0, "its width"),
    rows::nested<&Params::footprint, &mapping::Footprint::min_travel_m>(
        "min_travel_m", "m", 0.0, 10.0, "every this much driving is one pass"),
    rcs::param<&Params::min_footprint_share>("min_footprint_share", "", 0.01, 1.0,
                                             "a model under this share of the footprint is "
                                             "driven over"),
    rcs::param<&Params::drive_vote>("drive_vote", "", 0.0, 1e4,
                                    "per pass, times the model's share of the footprint"),
    rcs::param<&Params::bump_vote>("bump_vote", "", 0.0, 1e4,
                                   "a bumper cell against an obstacle model"),
    rcs::param<&Params::experience_scale>("experience_scale", "", 1e-3, 1e6,
                                          "votes at which experience weighs as much as geometry"),
    rcs::param<&Params::max_trust>("max_trust", "", 0.0, 1.0, "experience's weight at most"),
};

constexpr rcs::Param<Params> kOutputParams[] = {
    rcs::param<&Params::send_delta>("send_delta", "cost", 1, 250,
                                    "a cell goes out again once its value moved this far"),
};

// The learner's own rules over everything read, at the top of the file.
bool check_learner(const TerrainConfig& c, const TerrainConfig&, const rcs::ConfigTable& root,
                   rcs::ConfigError& error) {
  if (const char* why = check_terrain_params(c.params); why != nullptr) {
    error = root.error_at("", why);
    return false;
  }
  return true;
}

constexpr rcs::Section<TerrainConfig> kTerrainParams[] = {
    rcs::section<TerrainConfig>("", kTopParams),
    rcs::section<&TerrainConfig::params, check_cells>("cells", kCellParams),
    rcs::section<&TerrainConfig::params>("models", kModelParams),
    rcs::section<&TerrainConfig::params>("experience", kExperienceParams),
    rcs::section<&TerrainConfig::params>("output", kOutputParams),
    // No rows: the top level again, so that check_learner runs last and always.
    rcs::section<TerrainConfig, check_learner>("", {}),
};

}  // namespace

std::span<const rcs::Section<TerrainConfig>> terrain_params() {
  return kTerrainParams;
}

bool load_terrain_config(const std::string& path, TerrainConfig& out, rcs::ConfigError& error) {
  return rcs::load_params(path, terrain_params(), out, error);
}

bool parse_terrain_config(std::string_view text, const std::string& source_name, TerrainConfig& out,
                          rcs::ConfigError& error) {
  return rcs::parse_params(text, source_name, terrain_params(), out, error);
}

}  // namespace traverse::perception
