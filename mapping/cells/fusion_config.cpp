#include "mapping/cells/fusion_config.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace traverse::mapping::cells {

namespace {

// A vote larger than the confidence ceiling would be clamped silently: say so instead.
bool vote_within_max(const rcs::ConfigTable& t, std::string_view key, std::uint8_t vote,
                     std::uint8_t max, rcs::ConfigError& error) {
  if (vote <= max)
    return true;
  error = t.error_at(key, "must not exceed confidence.max (" + std::to_string(max) + ")");
  return false;
}

// [confidence] comes first: the votes of the later tables are checked against its max.
constexpr rcs::Param<FusionParams> kConfidenceParams[] = {
    rcs::param<&FusionParams::max_confidence>(
        "max", "conf", 1, 255, "ceiling of every confidence (per source, elevation)"),
    rcs::param<&FusionParams::min_evidence>("min_evidence", "conf", 1, 255,
                                            "a source takes part in the fused cost from this on"),
    rcs::param<&FusionParams::agree_band>("agree_band", "cost", 0, 250,
                                          "two costs this close are votes for the same class"),
};
bool check_confidence(const FusionParams& p, const FusionParams&, const rcs::ConfigTable& t,
                      rcs::ConfigError& error) {
  return vote_within_max(t, "min_evidence", p.min_evidence, p.max_confidence, error);
}

constexpr rcs::Param<FusionParams> kExperienceParams[] = {
    rcs::param<&FusionParams::drive_vote>("drive_vote", "conf", 1, 255,
                                          "free confidence per footprint pass (contact source)"),
};
bool check_experience(const FusionParams& p, const FusionParams&, const rcs::ConfigTable& t,
                      rcs::ConfigError& error) {
  return vote_within_max(t, "drive_vote", p.drive_vote, p.max_confidence, error);
}

constexpr rcs::Param<FusionParams> kElevationParams[] = {
    rcs::param<&FusionParams::elevation_vote>("vote", "conf", 1, 255,
                                              "elevation confidence per height sample"),
};
bool check_elevation(const FusionParams& p, const FusionParams&, const rcs::ConfigTable& t,
                     rcs::ConfigError& error) {
  return vote_within_max(t, "vote", p.elevation_vote, p.max_confidence, error);
}

// The rows of one [sources.<name>] table.
constexpr rcs::Param<SourceParams> kSourceParams[] = {
    rcs::param<&SourceParams::weight>(
        "weight", "", 0.0, 100.0, "W_s in the fused cost, renormalised over sources with evidence"),
    rcs::param<&SourceParams::vote>("vote", "conf", 1, 255,
                                    "confidence added by an agreeing observation"),
    rcs::param<&SourceParams::contrary>("contrary", "conf", 0, 255,
                                        "confidence removed by a disagreeing one"),
    rcs::param<&SourceParams::obstacle_contrary>(
        "obstacle_contrary", "conf", 0, 255,
        "removed instead of contrary when the source believes in an obstacle; 0: contrary"),
    rcs::param<&SourceParams::raise_only>("raise_only", "may raise the fused cost, never lower it"),
    rcs::param<&SourceParams::fill_only>("fill_only",
                                         "counts only where no other kind of source has evidence"),
    rcs::param<&SourceParams::floor_confidence>(
        "floor_confidence", "conf", 0, 255,
        "from this confidence on its cost is the least the fused cost can be; 0: never"),
};

// [sources] holds one table per source, [sources.<name>] (kSourceNames), each read by
// kSourceParams. The generic sections are one level deep, so this section's three functions
// (read, describe, keys) are written here over the same rows.
bool read_sources(const rcs::Section<FusionParams>&, const rcs::ConfigTable& t, FusionParams& p,
                  rcs::ConfigError& error) {
  std::vector<std::string_view> keys;
  for (const rcs::Param<SourceParams>& row : kSourceParams)
    keys.push_back(row.key);
  rcs::ConfigTable table;
  for (int s = 0; s < kSourceCount; ++s) {
    if (!t.has(kSourceNames[s]))
      continue;
    SourceParams& source = p.sources[s];
    if (!t.required_table(kSourceNames[s], table, error) || !table.check_keys(keys, error))
      return false;
    for (const rcs::Param<SourceParams>& row : kSourceParams) {
      if (!row.read(row, table, source, error))
        return false;
    }
    if (!vote_within_max(table, "vote", source.vote, p.max_confidence, error) ||
        !vote_within_max(table, "floor_confidence", source.floor_confidence, p.max_confidence,
                         error)) {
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

void describe_sources(const rcs::Section<FusionParams>& section, const FusionParams& p,
                      std::vector<rcs::ParamDoc>& out) {
  for (int s = 0; s < kSourceCount; ++s) {
    const std::string table = std::string(section.name) + "." + std::string(kSourceNames[s]);
    for (const rcs::Param<SourceParams>& row : kSourceParams) {
      out.push_back(rcs::ParamDoc{table + "." + std::string(row.key), std::string(row.unit),
                                  row.range_text(row), row.value_text(row, p.sources[s]),
                                  std::string(row.meaning)});
    }
  }
}

void source_table_names(const rcs::Section<FusionParams>&, std::vector<std::string_view>& out) {
  out.insert(out.end(), std::begin(kSourceNames), std::end(kSourceNames));
}

// Votes left at their defaults must fit a lowered max too; the mistake is then the max. Run after
// every table (a section with no rows at the top level), as a vote set later may fit it.
bool check_default_votes(const FusionParams& p, const FusionParams&, const rcs::ConfigTable& root,
                         rcs::ConfigError& error) {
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
  return true;
}

constexpr rcs::Section<FusionParams> kFusionParams[] = {
    rcs::section<FusionParams, check_confidence>("confidence", kConfidenceParams),
    rcs::section<FusionParams, check_experience>("experience", kExperienceParams),
    rcs::section<FusionParams, check_elevation>("elevation", kElevationParams),
    rcs::Section<FusionParams>{"sources", kSourceParams, std::size(kSourceParams), &read_sources,
                               &describe_sources, &source_table_names},
    rcs::section<FusionParams, check_default_votes>("",
                                                    std::span<const rcs::Param<FusionParams>>{}),
};

}  // namespace

std::span<const rcs::Section<FusionParams>> fusion_params() {
  return kFusionParams;
}

bool load_fusion_config(const std::string& path, FusionParams& out, rcs::ConfigError& error) {
  return rcs::load_params(path, fusion_params(), out, error);
}

bool parse_fusion_config(std::string_view text, const std::string& source_name, FusionParams& out,
                         rcs::ConfigError& error) {
  return rcs::parse_params(text, source_name, fusion_params(), out, error);
}

}  // namespace traverse::mapping::cells
