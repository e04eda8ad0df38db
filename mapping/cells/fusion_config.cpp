#include "mapping/cells/fusion_config.hpp"

#include <cstdint>
#include <string>

namespace traverse::mapping::cells {

namespace {

constexpr std::string_view kTopKeys[] = {"confidence", "experience", "elevation", "sources"};
constexpr std::string_view kConfidenceKeys[] = {"max", "min_evidence", "agree_band"};
constexpr std::string_view kExperienceKeys[] = {"drive_vote"};
constexpr std::string_view kElevationKeys[] = {"vote"};
constexpr std::string_view kSourceKeys[] = {
    "weight",     "vote",      "contrary",        "obstacle_contrary",
    "raise_only", "fill_only", "floor_confidence"};

// A vote larger than the confidence ceiling would be clamped silently: say so instead.
bool vote_within_max(const rcs::ConfigTable& t, std::string_view key, std::uint8_t vote,
                     std::uint8_t max, rcs::ConfigError& error) {
  if (vote <= max)
    return true;
  error = t.error_at(key, "must not exceed confidence.max (" + std::to_string(max) + ")");
  return false;
}

bool read_confidence(const rcs::ConfigTable& t, FusionParams& p, rcs::ConfigError& error) {
  if (!t.check_keys(kConfidenceKeys, error) ||
      !t.optional_integer<std::uint8_t>("max", 1, 255, p.max_confidence, error) ||
      !t.optional_integer<std::uint8_t>("min_evidence", 1, 255, p.min_evidence, error) ||
      !t.optional_integer<std::uint8_t>("agree_band", 0, 250, p.agree_band, error)) {
    return false;
  }
  return vote_within_max(t, "min_evidence", p.min_evidence, p.max_confidence, error);
}

bool read_source(const rcs::ConfigTable& t, SourceParams& s, std::uint8_t max,
                 rcs::ConfigError& error) {
  double weight = s.weight;
  if (!t.check_keys(kSourceKeys, error) ||
      !t.optional_number("weight", 0.0, 100.0, weight, error) ||
      !t.optional_integer<std::uint8_t>("vote", 1, 255, s.vote, error) ||
      !t.optional_integer<std::uint8_t>("contrary", 0, 255, s.contrary, error) ||
      !t.optional_integer<std::uint8_t>("obstacle_contrary", 0, 255, s.obstacle_contrary, error) ||
      !t.optional_bool("raise_only", s.raise_only, error) ||
      !t.optional_bool("fill_only", s.fill_only, error) ||
      !t.optional_integer<std::uint8_t>("floor_confidence", 0, 255, s.floor_confidence, error) ||
      !vote_within_max(t, "vote", s.vote, max, error) ||
      !vote_within_max(t, "floor_confidence", s.floor_confidence, max, error)) {
    return false;
  }
  s.weight = static_cast<float>(weight);
  return true;
}

bool read_sources(const rcs::ConfigTable& t, FusionParams& p, rcs::ConfigError& error) {
  if (!t.check_keys(kSourceNames, error))
    return false;
  rcs::ConfigTable table;
  for (int s = 0; s < kSourceCount; ++s) {
    if (t.has(kSourceNames[s]) && (!t.required_table(kSourceNames[s], table, error) ||
                                   !read_source(table, p.sources[s], p.max_confidence, error))) {
      return false;
    }
  }
  // With every weight at zero no cell could ever be known.
  float total = 0.0f;
  for (const SourceParams& s : p.sources)
    total += s.weight;
  if (total <= 0.0f) {
    error = t.error_at("", "at least one source weight must be above 0");
    return false;
  }
  return true;
}

bool read_config(const rcs::ConfigTable& root, FusionParams& out, rcs::ConfigError& error) {
  FusionParams p = out;
  rcs::ConfigTable table;
  if (!root.check_keys(kTopKeys, error))
    return false;
  // [confidence] first: the votes elsewhere are checked against its max.
  if (root.has("confidence") &&
      (!root.required_table("confidence", table, error) || !read_confidence(table, p, error))) {
    return false;
  }
  if (root.has("experience") &&
      (!root.required_table("experience", table, error) ||
       !table.check_keys(kExperienceKeys, error) ||
       !table.optional_integer<std::uint8_t>("drive_vote", 1, 255, p.drive_vote, error) ||
       !vote_within_max(table, "drive_vote", p.drive_vote, p.max_confidence, error))) {
    return false;
  }
  if (root.has("elevation") &&
      (!root.required_table("elevation", table, error) ||
       !table.check_keys(kElevationKeys, error) ||
       !table.optional_integer<std::uint8_t>("vote", 1, 255, p.elevation_vote, error) ||
       !vote_within_max(table, "vote", p.elevation_vote, p.max_confidence, error))) {
    return false;
  }
  if (root.has("sources") &&
      (!root.required_table("sources", table, error) || !read_sources(table, p, error))) {
    return false;
  }
  // Votes left at their defaults must fit a lowered max too; the mistake is then the max.
  const std::uint8_t votes[] = {p.drive_vote,      p.elevation_vote,  p.sources[0].vote,
                                p.sources[1].vote, p.sources[2].vote, p.sources[3].vote,
                                p.sources[4].vote};
  for (std::uint8_t v : votes) {
    if (v > p.max_confidence) {
      rcs::ConfigTable confidence;
      if (!root.required_table("confidence", confidence, error))
        return false;
      error = confidence.error_at("max", "is below a default vote (" + std::to_string(v) + ")");
      return false;
    }
  }
  out = p;
  return true;
}

}  // namespace

bool load_fusion_config(const std::string& path, FusionParams& out, rcs::ConfigError& error) {
  rcs::ConfigDocument document;
  return document.load_file(path, error) && read_config(document.root(), out, error);
}

bool parse_fusion_config(std::string_view text, const std::string& source_name, FusionParams& out,
                         rcs::ConfigError& error) {
  rcs::ConfigDocument document;
  return document.parse(text, source_name, error) && read_config(document.root(), out, error);
}

}  // namespace traverse::mapping::cells
