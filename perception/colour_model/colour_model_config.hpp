// The config file of SP1's colour classifier, config/color_model.toml (paper section 3.1.2;
// DESIGN.md sections 1 and 3): the camera and the ground area, learning thresholds, background
// sampling, temporal fusion, the cell range, and the model files. Start-up code only; mistakes come
// back as file:line:column: key errors through firmware_like/rcs/config_file.hpp.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "firmware_like/rcs/config_params.hpp"
#include "perception/colour_model/ground_projection.hpp"
#include "perception/colour_model/model_set.hpp"

namespace traverse::perception {

struct ColourModelConfig {
  GroundCamera camera;  // angles in radians here, degrees in the file
  GroundArea area;

  // Ground models and learning mode.
  int max_ground_models = 4;      // 1..kMaxGroundModels
  double match_distance = 0.35;   // Hellinger distance below which a histogram updates a model
  int learning_frames = 5;        // frames learning mode lasts after its last extension
  bool replace_when_full = true;  // false: the paper's rule, no learning once the pool is full
  float model_c = 1.0F;           // model fusion: weight of a new histogram
  float model_w_max = 20.0F;      // and the most the model's own weight grows to
  double max_turn_rate_rad_s = 10.0 * 3.14159265358979323846 / 180.0;
  double min_speed_mps = 0.05;  // slower than this is "not moving"

  // Background model.
  int background_samples = 2000;      // pixels sampled per frame; 0 switches background updates off
  int horizon_margin_px = 50;         // start-up sampling reaches this far below the horizon
  float background_threshold = 0.5F;  // P_t below this labels a pixel background
  std::uint64_t seed = 1;

  // Temporal fusion of probabilities and the cost.
  float fusion_c = 1.0F;
  float fusion_w_max = 5.0F;
  float unknown_probability = 0.5F;  // a colour no model has seen

  // Cost cells.
  double max_range_m = 10.0;  // the flat-world assumption holds near the vehicle only
  // Pixels costing at least this are obstacle pixels (0: none). They stand upright (paper section
  // 3.3): in each image column a run of them goes where its lowest pixel meets the ground, not
  // smeared out behind it along the flat ground.
  int obstacle_cost = 0;

  // Files, made absolute relative to the config file's folder by load_colour_model_config.
  std::vector<std::string> prior_files;
  std::string saved_models;  // empty: models are not remembered between runs
};

// The descriptor rows of config/color_model.toml (docs/config.md).
std::span<const rcs::Section<ColourModelConfig>> colour_model_params();

// On failure `out` is unchanged.
bool load_colour_model_config(const std::string& path, ColourModelConfig& out,
                              rcs::ConfigError& error);
// Relative file names stay as written.
bool parse_colour_model_config(std::string_view text, const std::string& source_name,
                               ColourModelConfig& out, rcs::ConfigError& error);

// Start-up: reads the configured a priori models into `models` (replacing its priors) and the
// last run's learned models when the saved file exists. A missing, damaged or refused file is
// reported in `messages` (one line each, naming the file) and skipped, never trusted; a missing
// saved file is normal on a first run and not reported. Returns the number of priors loaded.
struct ModelLoadReport {
  int priors_loaded = 0;
  bool saved_loaded = false;
  std::vector<std::string> messages;
};
ModelLoadReport load_configured_models(const ColourModelConfig& config, ModelSet& models);

}  // namespace traverse::perception
