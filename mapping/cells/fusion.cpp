#include "mapping/cells/fusion.hpp"

namespace traverse::mapping::cells {

namespace {

std::uint8_t add_clamped(std::uint8_t a, std::uint8_t b, std::uint8_t max) {
  const int sum = a + b;
  return static_cast<std::uint8_t>(sum < max ? sum : max);
}

bool same_class(Cost a, Cost b, std::uint8_t band) {
  // Lethal is a class of its own: no cost is "close" to it.
  if (a == kCostLethal || b == kCostLethal)
    return a == b;
  const int d = a > b ? a - b : b - a;
  return d <= band;
}

}  // namespace

void observe(SourceEvidence& e, Cost cost, std::uint8_t vote, std::uint8_t contrary,
             const FusionParams& params) {
  const std::uint8_t max = params.max_confidence;
  const std::uint8_t fresh = vote < max ? vote : max;
  if (e.confidence == 0) {
    e = {cost, fresh};
    return;
  }
  if (same_class(e.cost, cost, params.agree_band)) {
    if (e.cost != kCostLethal) {
      // Confidence-weighted mean, rounded to nearest: old belief weighs its confidence, the new
      // observation its vote.
      const int total = e.confidence + fresh;
      const int mixed = (e.cost * e.confidence + cost * fresh + total / 2) / total;
      e.cost = static_cast<Cost>(mixed);
    }
    e.confidence = add_clamped(e.confidence, fresh, max);
    return;
  }
  const std::uint8_t left =
      static_cast<std::uint8_t>(e.confidence > contrary ? e.confidence - contrary : 0);
  if (left < fresh)
    e = {cost, fresh};
  else
    e.confidence = left;
}

bool observe(MapCell& cell, Source source, Cost cost, const FusionParams& params) {
  const int s = index_of(source);
  if (s < 0 || s >= kSourceCount)
    return false;
  if (cost > kCostMaxTraversable && cost != kCostLethal)
    return false;
  if (cost == kCostLethal && source != Source::kContact)
    cost = kCostMaxTraversable;
  const SourceParams& p = params.sources[s];
  const SourceEvidence& belief = cell.sources[s];
  const bool against_obstacle = p.obstacle_contrary > 0 && belief.confidence > 0 &&
                                belief.cost >= kObstacleClassCost && belief.cost != kCostLethal &&
                                cost < kObstacleClassCost;
  observe(cell.sources[s], cost, p.vote, against_obstacle ? p.obstacle_contrary : p.contrary,
          params);
  return true;
}

bool withdraw(MapCell& cell, Source source, const FusionParams& params) {
  const int s = index_of(source);
  if (s < 0 || s >= kSourceCount)
    return false;
  SourceEvidence& e = cell.sources[s];
  const std::uint8_t contrary = params.sources[s].contrary;
  if (e.confidence > contrary)
    e.confidence = static_cast<std::uint8_t>(e.confidence - contrary);
  else
    e = SourceEvidence{};
  return true;
}

void driven_over(MapCell& cell, const FusionParams& params) {
  observe(cell.evidence(Source::kContact), kCostFree, params.drive_vote,
          params.of(Source::kContact).contrary, params);
}

void add_height(MapCell& cell, float z, bool obstacle, const FusionParams& params) {
  (obstacle ? cell.obstacle : cell.ground).add(z);
  cell.elevation_confidence =
      add_clamped(cell.elevation_confidence, params.elevation_vote, params.max_confidence);
}

Cost fuse_cell(const MapCell& cell, const FusionParams& params) {
  const SourceEvidence& contact = cell.evidence(Source::kContact);
  if (contact.cost == kCostLethal && contact.confidence >= params.min_evidence)
    return kCostLethal;
  bool counts[kSourceCount];   // the source has evidence of a cost
  bool firm_evidence = false;  // a source that is not fill-only knows the cell
  for (int s = 0; s < kSourceCount; ++s) {
    const SourceEvidence& e = cell.sources[s];
    counts[s] = e.confidence >= params.min_evidence && params.sources[s].weight > 0.0f &&
                e.cost <= kCostMaxTraversable;
    firm_evidence = firm_evidence || (counts[s] && !params.sources[s].fill_only);
  }
  float weighted = 0.0f, weights = 0.0f;      // every source that counts
  float others = 0.0f, other_weights = 0.0f;  // those that are not raise-only
  for (int s = 0; s < kSourceCount; ++s) {
    if (!counts[s] || (firm_evidence && params.sources[s].fill_only))
      continue;
    const SourceEvidence& e = cell.sources[s];
    const float w = params.sources[s].weight;
    weighted += w * static_cast<float>(e.cost);
    weights += w;
    if (!params.sources[s].raise_only) {
      others += w * static_cast<float>(e.cost);
      other_weights += w;
    }
  }
  if (weights <= 0.0f)
    return kCostUnknown;
  float mean = weighted / weights;
  if (other_weights > 0.0f && others / other_weights > mean)
    mean = others / other_weights;
  for (int s = 0; s < kSourceCount; ++s) {
    const std::uint8_t floor = params.sources[s].floor_confidence;
    const SourceEvidence& e = cell.sources[s];
    const bool counted = counts[s] && !(firm_evidence && params.sources[s].fill_only);
    if (floor > 0 && counted && e.confidence >= floor && e.cost > mean)
      mean = e.cost;
  }
  mean += 0.5f;
  const float max = static_cast<float>(kCostMaxTraversable);
  return static_cast<Cost>(mean < max ? mean : max);
}

}  // namespace traverse::mapping::cells
