#include "mapping/world_model/wm_config.hpp"

namespace traverse::mapping::wm {

namespace {

constexpr std::string_view kTopKeys[] = {"footprint", "wm1", "wm2", "memory"};
constexpr std::string_view kFootprintKeys[] = {"length_m", "width_m", "min_travel_m"};
constexpr std::string_view kNodeKeys[] = {"max_batches_per_input", "height_obstacle_cost",
                                          "stereo_obstacle_contrary"};
constexpr std::string_view kMemoryKeys[] = {"map_file", "a_priori_map", "prior_confidence_scale"};

bool read_node(const rcs::ConfigTable& root, std::string_view key, WmCommonConfig& c,
               rcs::ConfigError& error) {
  if (!root.has(key))
    return true;
  rcs::ConfigTable t;
  return root.required_table(key, t, error) && t.check_keys(kNodeKeys, error) &&
         t.optional_integer<int>("max_batches_per_input", 1, 1024, c.max_batches_per_input,
                                 error) &&
         t.optional_integer<Cost>("height_obstacle_cost", 0, kCostMaxTraversable,
                                  c.height_obstacle_cost, error) &&
         t.optional_integer<std::uint8_t>("stereo_obstacle_contrary", 0, 255,
                                          c.stereo_obstacle_contrary, error);
}

bool read_config(const rcs::ConfigTable& root, WorldModelConfig& out, rcs::ConfigError& error) {
  WorldModelConfig c = out;
  if (!root.check_keys(kTopKeys, error))
    return false;
  rcs::ConfigTable t;
  if (root.has("footprint")) {
    cells::Footprint f = c.wm1.footprint;
    if (!root.required_table("footprint", t, error) || !t.check_keys(kFootprintKeys, error) ||
        !t.optional_number("length_m", 0.05, 10.0, f.length_m, error) ||
        !t.optional_number("width_m", 0.05, 10.0, f.width_m, error) ||
        !t.optional_number("min_travel_m", 0.0, 10.0, f.min_travel_m, error)) {
      return false;
    }
    c.wm1.footprint = f;
    c.wm2.footprint = f;
  }
  if (!read_node(root, "wm1", c.wm1, error) || !read_node(root, "wm2", c.wm2, error))
    return false;
  if (root.has("memory")) {
    if (!root.required_table("memory", t, error) || !t.check_keys(kMemoryKeys, error) ||
        !t.optional_string("map_file", c.memory.map_file, error) ||
        !t.optional_string("a_priori_map", c.memory.a_priori_map, error) ||
        !t.optional_number("prior_confidence_scale", 0.0, 1.0, c.memory.prior_confidence_scale,
                           error)) {
      return false;
    }
    if (c.memory.prior_confidence_scale <= 0.0) {
      error = t.error_at("prior_confidence_scale", "must be above 0 (a prior of no weight)");
      return false;
    }
    // Saved-file paths are bounded (rcs::kSavedMaxPath): refuse now, not at the first save.
    if (c.memory.map_file.size() > 400) {
      error = t.error_at("map_file", "path longer than 400 characters");
      return false;
    }
    if (c.memory.a_priori_map.size() > 400) {
      error = t.error_at("a_priori_map", "path longer than 400 characters");
      return false;
    }
  }
  out = c;
  return true;
}

}  // namespace

cells::FusionParams fusion_for(const WmCommonConfig& node, const cells::FusionParams& fusion) {
  cells::FusionParams p = fusion;
  if (node.stereo_obstacle_contrary > 0)
    p.sources[cells::index_of(cells::Source::kStereo)].obstacle_contrary =
        node.stereo_obstacle_contrary;
  return p;
}

bool load_world_model_config(const std::string& path, WorldModelConfig& out,
                             rcs::ConfigError& error) {
  rcs::ConfigDocument document;
  return document.load_file(path, error) && read_config(document.root(), out, error);
}

bool parse_world_model_config(std::string_view text, const std::string& source_name,
                              WorldModelConfig& out, rcs::ConfigError& error) {
  rcs::ConfigDocument document;
  return document.parse(text, source_name, error) && read_config(document.root(), out, error);
}

}  // namespace traverse::mapping::wm
