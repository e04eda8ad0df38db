#include "perception/colour_model/colour_model_config.hpp"

#include <filesystem>

#include "perception/colour_model/image_reduce.hpp"
#include "perception/colour_model/model_set.hpp"
#include "perception/config_rows.hpp"

namespace traverse::perception {

namespace {

namespace rows = config_rows;
using Config = ColourModelConfig;

// [camera] is the one table the file must have.
bool require_camera(const Config&, const Config&, const rcs::ConfigTable& root,
                    rcs::ConfigError& error) {
  rcs::ConfigTable camera;
  return root.required_table("camera", camera, error);
}

constexpr rcs::Param<GroundCamera> kCameraParams[] = {
    rows::required_integer<&GroundCamera::width>("width", "px", kReducedWidth, kColourMaxImageWidth,
                                                 "the full-resolution colour image of one eye"),
    rows::required_integer<&GroundCamera::height>("height", "px", kReducedHeight,
                                                  kColourMaxImageHeight, "its height"),
    rows::required<&GroundCamera::focal_px>("focal_px", "px", 1.0, 1e5, "pinhole focal length"),
    rows::required<&GroundCamera::cx>("cx", "px", -1e4, 1e4,
                                      "principal point; pixel centres at integers"),
    rows::required<&GroundCamera::cy>("cy", "px", -1e4, 1e4, "principal point, row"),
    rcs::param<&GroundCamera::x_m>("x_m", "m", -5.0, 5.0, "optical centre, vehicle frame: forward"),
    rcs::param<&GroundCamera::y_m>("y_m", "m", -5.0, 5.0, "left"),
    rows::required<&GroundCamera::z_m>("z_m", "m", 0.05, 5.0, "up"),
    rows::degrees<&GroundCamera::pitch_rad>("pitch_deg", -89.0, 89.0,
                                            "positive tilts the camera down"),
    rows::degrees<&GroundCamera::yaw_rad>("yaw_deg", -180.0, 180.0,
                                          "positive turns it to the left"),
};

constexpr rcs::Param<GroundArea> kAreaParams[] = {
    rcs::param<&GroundArea::near_m>("near_m", "m", 0.0, 20.0,
                                    "from the vehicle origin to the assumed ground's near edge"),
    rcs::param<&GroundArea::length_m>("length_m", "m", 0.1, 20.0, "its length"),
    rcs::param<&GroundArea::width_m>("width_m", "m", 0.1, 10.0, "its width"),
};

constexpr rcs::Param<Config> kLearningParams[] = {
    rcs::param<&Config::max_ground_models>("max_ground_models", "", 1, kMaxGroundModels,
                                           "learned ground models; a priori ones are extra"),
    rcs::param<&Config::match_distance>("match_distance", "", 0.0, 1.0,
                                        "Hellinger distance below which a histogram updates a "
                                        "model"),
    rcs::param<&Config::learning_frames>("learning_frames", "frames", 1, 1000,
                                         "learning mode lasts this long after its last "
                                         "extension"),
    rcs::param<&Config::replace_when_full>("replace_when_full",
                                           "a full pool replaces its least-used model"),
    rcs::param<&Config::model_c>("model_c", "", 1e-3, 1e3,
                                 "model fusion: weight of a new "
                                 "histogram"),
    rcs::param<&Config::model_w_max>("model_w_max", "", 1e-3, 1e6,
                                     "the most a model's own weight grows to"),
    rows::scaled<rows::kRadPerDeg, &Config::max_turn_rate_rad_s>(
        "max_turn_rate_deg_s", "deg/s", 0.0, 360.0, "no learning while turning faster"),
    rcs::param<&Config::min_speed_mps>("min_speed_mps", "m/s", 0.0, 5.0,
                                       "nor while slower (stationary)"),
};

constexpr rcs::Param<Config> kBackgroundParams[] = {
    rcs::param<&Config::background_samples>("samples", "px", 0, 100000,
                                            "pixels sampled per frame; 0: no background updates"),
    rcs::param<&Config::horizon_margin_px>("horizon_margin_px", "px", 0, kColourMaxImageHeight,
                                           "start-up samples reach this far below the horizon"),
    rcs::param<&Config::background_threshold>("threshold", "", 0.0, 1.0,
                                              "P_t below this labels a pixel background"),
    rcs::param<&Config::seed>("seed", "", 0, INT64_MAX, "the sampler's seed"),
};

constexpr rcs::Param<Config> kFusionParams[] = {
    rcs::param<&Config::fusion_c>("c", "", 1e-3, 1e3, "P_t = (w P_{t-1} + c P) / (w + c)"),
    rcs::param<&Config::fusion_w_max>("w_max", "", 0.0, 1e6, "w = min(w + c, w_max)"),
    rcs::param<&Config::unknown_probability>("unknown_probability", "", 0.0, 1.0,
                                             "P_ground of a colour no model has seen"),
};

constexpr rcs::Param<Config> kCellsParams[] = {
    rcs::param<&Config::max_range_m>("max_range_m", "m", 0.5, 40.0,
                                     "farther ground points are not sent (flat world)"),
    rcs::param<&Config::obstacle_cost>("obstacle_cost", "cost", 0, 250,
                                       "pixels costing at least this stand upright; 0: off"),
};

// load_colour_model_config makes the file name absolute afterwards.
constexpr rcs::Param<Config> kModelsParams[] = {
    rcs::param<&Config::saved_models>("saved",
                                      "learned models, saved at the end of a run and "
                                      "loaded at start; empty: none"),
};

// Not a parameter row: [[prior]] is an array of tables, read here by hand. It replaces the list
// whether or not the file has any.
bool read_priors(const rcs::Param<Config>& p, const rcs::ConfigTable& root, Config& c,
                 rcs::ConfigError& error) {
  constexpr std::string_view kPriorKeys[] = {"file"};
  std::vector<rcs::ConfigTable> priors;
  if (!root.table_array(p.key, priors, error))
    return false;
  if (priors.size() > static_cast<std::size_t>(kMaxPriorModels)) {
    error = priors[kMaxPriorModels].error_at("file", "more a priori models than the pool holds (" +
                                                         std::to_string(kMaxPriorModels) + ")");
    return false;
  }
  c.prior_files.clear();
  for (const rcs::ConfigTable& prior : priors) {
    std::string file;
    if (!prior.check_keys(kPriorKeys, error) || !prior.required_string("file", file, error))
      return false;
    c.prior_files.push_back(file);
  }
  return true;
}

std::string priors_value(const rcs::Param<Config>&, const Config& c) {
  std::string text = "[";
  for (const std::string& file : c.prior_files)
    text += (text.size() > 1 ? ", " : "") + rcs::quoted(file);
  return text + "]";
}

std::string priors_range(const rcs::Param<Config>&) {
  return "[[prior]] file = text, at most " + std::to_string(kMaxPriorModels);
}

constexpr rcs::Param<Config> priors_row() {
  rcs::Param<Config> p{};
  p.key = "prior";
  p.meaning = "a priori model files (config/color_models/)";
  p.read = &read_priors;
  p.value_text = &priors_value;
  p.range_text = &priors_range;
  return p;
}

constexpr rcs::Param<Config> kPriorParams[] = {priors_row()};

// Rules between fields, reported where a reader would change them.
bool check_config(const Config& c, const Config&, const rcs::ConfigTable& root,
                  rcs::ConfigError& error) {
  if (c.model_w_max < c.model_c) {
    error = root.error_at("learning", "model_w_max must be at least model_c");
    return false;
  }
  return true;
}

constexpr rcs::Section<Config> kColourModelParams[] = {
    rcs::section<Config, require_camera>("", {}),  // no rows: the check only
    rcs::section<&Config::camera>("camera", kCameraParams),
    rcs::section<&Config::area>("ground_area", kAreaParams),
    rcs::section<Config>("learning", kLearningParams),
    rcs::section<Config>("background", kBackgroundParams),
    rcs::section<Config>("fusion", kFusionParams),
    rcs::section<Config>("cells", kCellsParams),
    rcs::section<Config>("models", kModelsParams),
    rcs::section<Config, check_config>("", kPriorParams),
};

}  // namespace

std::span<const rcs::Section<ColourModelConfig>> colour_model_params() {
  return kColourModelParams;
}

bool load_colour_model_config(const std::string& path, ColourModelConfig& out,
                              rcs::ConfigError& error) {
  rcs::ConfigDocument document;
  ColourModelConfig config = out;
  if (!document.load_file(path, error) ||
      !rcs::read_params(document.root(), colour_model_params(), config, error)) {
    return false;
  }
  // The file names this file wrote are relative to its folder.
  std::filesystem::path base = std::filesystem::path(path).parent_path();
  if (base.empty())
    base = ".";
  if (document.root().has("models") && !config.saved_models.empty())
    config.saved_models = (base / config.saved_models).lexically_normal().string();
  for (std::string& file : config.prior_files)
    file = (base / file).lexically_normal().string();
  out = std::move(config);
  return true;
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
  return rcs::parse_params(text, source_name, colour_model_params(), out, error);
}

}  // namespace traverse::perception
