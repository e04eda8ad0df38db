#include "perception/colour_model/colour_model_config.hpp"

#include <filesystem>
#include <numbers>

#include "perception/colour_model/image_reduce.hpp"
#include "perception/colour_model/model_set.hpp"

namespace traverse::perception {

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

constexpr std::string_view kTopKeys[] = {"camera", "ground_area", "learning", "background",
                                         "fusion", "cells",       "models",   "prior"};
constexpr std::string_view kCameraKeys[] = {"width", "height", "focal_px", "cx",        "cy",
                                            "x_m",   "y_m",    "z_m",      "pitch_deg", "yaw_deg"};
constexpr std::string_view kAreaKeys[] = {"near_m", "length_m", "width_m"};
constexpr std::string_view kLearningKeys[] = {
    "max_ground_models", "match_distance", "learning_frames",     "replace_when_full",
    "model_c",           "model_w_max",    "max_turn_rate_deg_s", "min_speed_mps"};
constexpr std::string_view kBackgroundKeys[] = {"samples", "horizon_margin_px", "threshold",
                                                "seed"};
constexpr std::string_view kFusionKeys[] = {"c", "w_max", "unknown_probability"};
constexpr std::string_view kCellsKeys[] = {"max_range_m", "obstacle_cost"};
constexpr std::string_view kModelsKeys[] = {"saved"};
constexpr std::string_view kPriorKeys[] = {"file"};

bool read_camera(const rcs::ConfigTable& t, GroundCamera& c, rcs::ConfigError& error) {
  double pitch = c.pitch_rad / kDeg, yaw = c.yaw_rad / kDeg;
  if (!t.check_keys(kCameraKeys, error) ||
      !t.required_integer<int>("width", kReducedWidth, kColourMaxImageWidth, c.width, error) ||
      !t.required_integer<int>("height", kReducedHeight, kColourMaxImageHeight, c.height, error) ||
      !t.required_number("focal_px", 1.0, 1e5, c.focal_px, error) ||
      !t.required_number("cx", -1e4, 1e4, c.cx, error) ||
      !t.required_number("cy", -1e4, 1e4, c.cy, error) ||
      !t.optional_number("x_m", -5.0, 5.0, c.x_m, error) ||
      !t.optional_number("y_m", -5.0, 5.0, c.y_m, error) ||
      !t.required_number("z_m", 0.05, 5.0, c.z_m, error) ||
      !t.optional_number("pitch_deg", -89.0, 89.0, pitch, error) ||
      !t.optional_number("yaw_deg", -180.0, 180.0, yaw, error)) {
    return false;
  }
  c.pitch_rad = pitch * kDeg;
  c.yaw_rad = yaw * kDeg;
  return true;
}

bool read_learning(const rcs::ConfigTable& t, ColourModelConfig& c, rcs::ConfigError& error) {
  double turn = c.max_turn_rate_rad_s / kDeg;
  double model_c = c.model_c, model_w_max = c.model_w_max;
  if (!t.check_keys(kLearningKeys, error) ||
      !t.optional_integer<int>("max_ground_models", 1, kMaxGroundModels, c.max_ground_models,
                               error) ||
      !t.optional_number("match_distance", 0.0, 1.0, c.match_distance, error) ||
      !t.optional_integer<int>("learning_frames", 1, 1000, c.learning_frames, error) ||
      !t.optional_bool("replace_when_full", c.replace_when_full, error) ||
      !t.optional_number("model_c", 1e-3, 1e3, model_c, error) ||
      !t.optional_number("model_w_max", 1e-3, 1e6, model_w_max, error) ||
      !t.optional_number("max_turn_rate_deg_s", 0.0, 360.0, turn, error) ||
      !t.optional_number("min_speed_mps", 0.0, 5.0, c.min_speed_mps, error)) {
    return false;
  }
  c.max_turn_rate_rad_s = turn * kDeg;
  c.model_c = static_cast<float>(model_c);
  c.model_w_max = static_cast<float>(model_w_max);
  return true;
}

bool read_config(const rcs::ConfigTable& root, const std::filesystem::path& base,
                 ColourModelConfig& out, rcs::ConfigError& error) {
  ColourModelConfig config = out;
  rcs::ConfigTable t;
  if (!root.check_keys(kTopKeys, error))
    return false;
  if (!root.required_table("camera", t, error) || !read_camera(t, config.camera, error))
    return false;
  if (root.has("ground_area") &&
      (!root.required_table("ground_area", t, error) || !t.check_keys(kAreaKeys, error) ||
       !t.optional_number("near_m", 0.0, 20.0, config.area.near_m, error) ||
       !t.optional_number("length_m", 0.1, 20.0, config.area.length_m, error) ||
       !t.optional_number("width_m", 0.1, 10.0, config.area.width_m, error))) {
    return false;
  }
  if (root.has("learning") &&
      (!root.required_table("learning", t, error) || !read_learning(t, config, error))) {
    return false;
  }
  double threshold = config.background_threshold;
  std::int64_t seed = static_cast<std::int64_t>(config.seed);
  if (root.has("background") &&
      (!root.required_table("background", t, error) || !t.check_keys(kBackgroundKeys, error) ||
       !t.optional_integer<int>("samples", 0, 100000, config.background_samples, error) ||
       !t.optional_integer<int>("horizon_margin_px", 0, kColourMaxImageHeight,
                                config.horizon_margin_px, error) ||
       !t.optional_number("threshold", 0.0, 1.0, threshold, error) ||
       !t.optional_integer<std::int64_t>("seed", 0, INT64_MAX, seed, error))) {
    return false;
  }
  config.background_threshold = static_cast<float>(threshold);
  config.seed = static_cast<std::uint64_t>(seed);
  double fc = config.fusion_c, fw = config.fusion_w_max, unknown = config.unknown_probability;
  if (root.has("fusion") &&
      (!root.required_table("fusion", t, error) || !t.check_keys(kFusionKeys, error) ||
       !t.optional_number("c", 1e-3, 1e3, fc, error) ||
       !t.optional_number("w_max", 0.0, 1e6, fw, error) ||
       !t.optional_number("unknown_probability", 0.0, 1.0, unknown, error))) {
    return false;
  }
  config.fusion_c = static_cast<float>(fc);
  config.fusion_w_max = static_cast<float>(fw);
  config.unknown_probability = static_cast<float>(unknown);
  if (root.has("cells") &&
      (!root.required_table("cells", t, error) || !t.check_keys(kCellsKeys, error) ||
       !t.optional_number("max_range_m", 0.5, 40.0, config.max_range_m, error) ||
       !t.optional_integer<int>("obstacle_cost", 0, 250, config.obstacle_cost, error))) {
    return false;
  }
  if (root.has("models")) {
    if (!root.required_table("models", t, error) || !t.check_keys(kModelsKeys, error) ||
        !t.optional_string("saved", config.saved_models, error)) {
      return false;
    }
    if (!config.saved_models.empty() && !base.empty())
      config.saved_models = (base / config.saved_models).lexically_normal().string();
  }
  std::vector<rcs::ConfigTable> priors;
  if (!root.table_array("prior", priors, error))
    return false;
  if (priors.size() > static_cast<std::size_t>(kMaxPriorModels)) {
    error = priors[kMaxPriorModels].error_at("file", "more a priori models than the pool holds (" +
                                                         std::to_string(kMaxPriorModels) + ")");
    return false;
  }
  config.prior_files.clear();
  for (const rcs::ConfigTable& p : priors) {
    std::string file;
    if (!p.check_keys(kPriorKeys, error) || !p.required_string("file", file, error))
      return false;
    config.prior_files.push_back(base.empty() ? file : (base / file).lexically_normal().string());
  }
  // Rules between fields, reported where a reader would change them.
  if (config.model_w_max < config.model_c) {
    error = root.error_at("learning", "model_w_max must be at least model_c");
    return false;
  }
  out = std::move(config);
  return true;
}

}  // namespace

bool load_colour_model_config(const std::string& path, ColourModelConfig& out,
                              rcs::ConfigError& error) {
  rcs::ConfigDocument document;
  const std::filesystem::path base = std::filesystem::path(path).parent_path();
  return document.load_file(path, error) &&
         read_config(document.root(), base.empty() ? std::filesystem::path(".") : base, out, error);
}

ModelLoadReport load_configured_models(const ColourModelConfig& config, ModelSet& models) {
  ModelLoadReport report;
  models.prior_count = 0;
  for (const std::string& file : config.prior_files) {
    PriorModel prior;
    const rcs::SavedResult r = load_prior_model(file, prior);
    if (!r.ok()) {
      report.messages.emplace_back(r.what());
      continue;
    }
    models.priors[models.prior_count++] = prior;
  }
  report.priors_loaded = models.prior_count;
  if (!config.saved_models.empty()) {
    const rcs::SavedResult r = load_model_set(config.saved_models, models);
    if (r.ok()) {
      report.saved_loaded = true;
      // The pool may have shrunk since the file was written: keep the most-used models.
      while (models.ground_count > config.max_ground_models) {
        int least = 0;
        for (int i = 1; i < models.ground_count; ++i) {
          if (models.ground[i].uses < models.ground[least].uses)
            least = i;
        }
        models.ground[least] = models.ground[models.ground_count - 1];
        --models.ground_count;
      }
    } else if (r.error != rcs::SavedError::kMissing) {
      report.messages.emplace_back(r.what());
    }
  }
  return report;
}

bool parse_colour_model_config(std::string_view text, const std::string& source_name,
                               ColourModelConfig& out, rcs::ConfigError& error) {
  rcs::ConfigDocument document;
  return document.parse(text, source_name, error) && read_config(document.root(), {}, out, error);
}

}  // namespace traverse::perception
