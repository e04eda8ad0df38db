#include "mapping/world_model/wm_config.hpp"

#include <string>
#include <vector>

namespace traverse::mapping::wm {

namespace {

// One footprint for both nodes: [footprint] fills wm1's and wm2's (the vehicle has one body).
constexpr rcs::Param<cells::Footprint> kFootprintParams[] = {
    rcs::param<&cells::Footprint::length_m>(
        "length_m", "m", 0.05, 10.0, "the vehicle's body along its heading, centred on the pose"),
    rcs::param<&cells::Footprint::width_m>("width_m", "m", 0.05, 10.0, "and across it"),
    rcs::param<&cells::Footprint::min_travel_m>(
        "min_travel_m", "m", 0.0, 10.0, "vote again only after moving this far; 0: every cycle"),
};

// The generic sections fill one member; this one reads a copy of wm1's footprint and gives it to
// both nodes, so its read, describe and keys functions are written here over the rows.
bool read_footprint(const rcs::Section<WorldModelConfig>&, const rcs::ConfigTable& t,
                    WorldModelConfig& c, rcs::ConfigError& error) {
  cells::Footprint f = c.wm1.footprint;
  for (const rcs::Param<cells::Footprint>& row : kFootprintParams) {
    if (!row.read(row, t, f, error))
      return false;
  }
  c.wm1.footprint = f;
  c.wm2.footprint = f;
  return true;
}

void describe_footprint(const rcs::Section<WorldModelConfig>& section, const WorldModelConfig& c,
                        std::vector<rcs::ParamDoc>& out) {
  for (const rcs::Param<cells::Footprint>& row : kFootprintParams) {
    out.push_back(rcs::ParamDoc{std::string(section.name) + "." + std::string(row.key),
                                std::string(row.unit), row.range_text(row),
                                row.value_text(row, c.wm1.footprint), std::string(row.meaning)});
  }
}

void footprint_keys(const rcs::Section<WorldModelConfig>&, std::vector<std::string_view>& out) {
  for (const rcs::Param<cells::Footprint>& row : kFootprintParams)
    out.push_back(row.key);
}

// [wm1] and [wm2].
constexpr rcs::Param<WmCommonConfig> kNodeParams[] = {
    rcs::param<&WmCommonConfig::max_batches_per_input>(
        "max_batches_per_input", "", 1, 1024,
        "batches taken from each input per cycle; the rest wait"),
    rcs::param<&WmCommonConfig::height_obstacle_cost>(
        "height_obstacle_cost", "cost", 0, kCostMaxTraversable,
        "a measured height of a cell this costly is an obstacle height, else a ground height"),
    rcs::param<&WmCommonConfig::stereo_obstacle_contrary>(
        "stereo_obstacle_contrary", "conf", 0, 255,
        "replaces mapping.toml's stereo obstacle_contrary in this node; 0: keep it"),
};

constexpr rcs::Param<Wm2Config> kMemoryParams[] = {
    rcs::param<&Wm2Config::map_file>("map_file",
                                     "the remembered WM2 map, loaded and saved; empty: none"),
    rcs::param<&Wm2Config::a_priori_map>("a_priori_map",
                                         "loaded instead when map_file cannot be; empty: none"),
    rcs::param<&Wm2Config::prior_confidence_scale>(
        "prior_confidence_scale", "", 0.0, 1.0,
        "a remembered confidence enters the cell times this; above 0"),
    rcs::param<&Wm2Config::checkpoint_period_s>(
        "checkpoint_period_s", "s", 0.0, 3600.0,
        "map memory and route written to FILE.checkpoint this often while running; 0: never"),
};

bool check_memory(const Wm2Config& memory, const WorldModelConfig&, const rcs::ConfigTable& t,
                  rcs::ConfigError& error) {
  if (memory.prior_confidence_scale <= 0.0) {
    error = t.error_at("prior_confidence_scale", "must be above 0 (a prior of no weight)");
    return false;
  }
  // Saved-file paths are bounded (rcs::kSavedMaxPath): refuse now, not at the first save.
  if (memory.map_file.size() > 400) {
    error = t.error_at("map_file", "path longer than 400 characters");
    return false;
  }
  if (memory.a_priori_map.size() > 400) {
    error = t.error_at("a_priori_map", "path longer than 400 characters");
    return false;
  }
  return true;
}

constexpr rcs::Section<WorldModelConfig> kWorldModelParams[] = {
    rcs::Section<WorldModelConfig>{"footprint", kFootprintParams, std::size(kFootprintParams),
                                   &read_footprint, &describe_footprint, &footprint_keys},
    rcs::section<&WorldModelConfig::wm1>("wm1", kNodeParams),
    rcs::section<&WorldModelConfig::wm2>("wm2", kNodeParams),
    rcs::section<&WorldModelConfig::memory, check_memory>("memory", kMemoryParams),
};

}  // namespace

std::span<const rcs::Section<WorldModelConfig>> world_model_params() {
  return kWorldModelParams;
}

cells::FusionParams fusion_for(const WmCommonConfig& node, const cells::FusionParams& fusion) {
  cells::FusionParams p = fusion;
  if (node.stereo_obstacle_contrary > 0)
    p.sources[cells::index_of(cells::Source::kStereo)].obstacle_contrary =
        node.stereo_obstacle_contrary;
  return p;
}

bool load_world_model_config(const std::string& path, WorldModelConfig& out,
                             rcs::ConfigError& error) {
  return rcs::load_params(path, world_model_params(), out, error);
}

bool parse_world_model_config(std::string_view text, const std::string& source_name,
                              WorldModelConfig& out, rcs::ConfigError& error) {
  return rcs::parse_params(text, source_name, world_model_params(), out, error);
}

}  // namespace traverse::mapping::wm
