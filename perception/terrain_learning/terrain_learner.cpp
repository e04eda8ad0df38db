#include "perception/terrain_learning/terrain_learner.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "firmware_like/rcs/wire.hpp"
#include "perception/obstacles/cost_cells.hpp"
#include "perception/obstacles/vehicle_frame.hpp"

namespace traverse::perception {

namespace {

constexpr std::uint8_t kMaxCost = 250;

bool is_power_of_two(int v) {
  return v > 0 && (v & (v - 1)) == 0;
}

// Halves both counts together once they pass kModelLabelCap (the obstacle share stays).
void cap_labels(TerrainModel& m) {
  if (m.ground + m.obstacle > kModelLabelCap) {
    m.ground *= 0.5f;
    m.obstacle *= 0.5f;
  }
}

}  // namespace

const char* check_terrain_params(const TerrainLearnerParams& p) {
  if (p.min_points < 1 || p.min_points > kTerrainMaxSamples)
    return "min_points must be in 1..255";
  if (!(p.purity > 0.5 && p.purity <= 1.0))
    return "purity must be in (0.5, 1]";
  if (!(p.match_distance > 0.0f))
    return "match_distance must be above 0";
  if (!(p.model_weight_max >= 1.0f))
    return "model_weight_max must be at least 1";
  if (!(p.footprint.length_m > 0.0 && p.footprint.width_m > 0.0))
    return "the footprint must have a length and a width";
  if (!(p.min_footprint_share > 0.0 && p.min_footprint_share <= 1.0))
    return "min_footprint_share must be in (0, 1]";
  if (!(p.drive_vote >= 0.0f && p.bump_vote >= 0.0f))
    return "votes must not be negative";
  if (!(p.experience_scale > 0.0f))
    return "experience_scale must be above 0";
  if (!(p.max_trust >= 0.0f && p.max_trust <= 1.0f))
    return "max_trust must be in 0..1";
  if (p.send_delta < 1 || p.send_delta > kMaxCost)
    return "send_delta must be in 1..250";
  return nullptr;
}

namespace {

float geometry_share(const TerrainModel& m) {
  const float labelled = m.ground + m.obstacle;
  return labelled > 0.0f ? m.obstacle / labelled : 0.0f;
}

std::uint8_t share_cost(float share) {
  return static_cast<std::uint8_t>(std::lround(kMaxCost * std::clamp(share, 0.0f, 1.0f)));
}

}  // namespace

std::uint8_t geometry_cost(const TerrainModel& m) {
  return share_cost(geometry_share(m));
}

std::uint8_t model_cost(const TerrainModel& m, const TerrainLearnerParams& p) {
  const float geometry = geometry_share(m);
  const float experience = m.driven + m.bumped;
  float trust = experience / (experience + p.experience_scale);
  trust = trust < p.max_trust ? trust : p.max_trust;
  const float found = experience > 0.0f ? m.bumped / experience : 0.0f;
  return share_cost((1.0f - trust) * geometry + trust * found);
}

TerrainLearner::TerrainLearner(const TerrainLearnerParams& params)
    : params_(params), map_(std::make_unique<Map>(kTerrainCellM)) {}

void TerrainLearner::consider_example(TerrainCell& cell, TerrainFrameReport& report) {
  const int labelled = cell.ground + cell.obstacle;
  const int major = std::max<int>(cell.ground, cell.obstacle);
  if (cell.samples.count < params_.min_points ||
      static_cast<double>(major) < params_.purity * labelled)
    return;
  const TerrainFeatures f = normalise(cell.samples);
  // Ground examples join ground models and obstacle examples obstacle models: a bush that looks
  // like the grass beside it must not be averaged into the grass's traversability (nor the grass
  // into the bush's), whatever the colours say.
  const bool obstacle = cell.obstacle > cell.ground;
  int best = -1;
  float best_distance = params_.match_distance;
  for (int m = 0; m < models_.count; ++m) {
    const TerrainModel& model = models_.models[static_cast<std::size_t>(m)];
    if (model.obstacle_class != obstacle)
      continue;
    const float d = feature_distance(f, model.appearance, params_.weights);
    if (d < best_distance) {
      best = m;
      best_distance = d;
    }
  }
  if (best < 0) {
    if (models_.count >= kMaxTerrainModels) {
      ++report.pool_full;
      return;
    }
    best = models_.count++;
    models_.models[static_cast<std::size_t>(best)] =
        TerrainModel{f, obstacle, 1.0f, 0.0f, 0.0f, 0.0f, 0.0f};
    ++report.new_models;
  } else {
    TerrainModel& m = models_.models[static_cast<std::size_t>(best)];
    blend_into(m.appearance, f, std::min(m.examples, params_.model_weight_max));
    m.examples += 1.0f;
  }
  TerrainModel& m = models_.models[static_cast<std::size_t>(best)];
  m.ground += cell.ground;
  m.obstacle += cell.obstacle;
  cap_labels(m);
  cell.model = static_cast<std::int8_t>(best);
  cell.example = 1;
  ++report.examples;
}

TerrainFrameReport TerrainLearner::learn(const msg::LabelledPoints& points, bool moving) {
  TerrainFrameReport report;
  ++counters_.frames;
  if (!moving) {
    ++counters_.frames_not_learned;
    return report;
  }
  report.learned = true;
  const VehicleToLocal to_local(PlanarPose{points.pose_x_m, points.pose_y_m, points.pose_yaw_rad});
  const std::uint32_t n = std::min<std::uint32_t>(points.count, msg::kLabelledPointCapacity);
  if (points.count > msg::kLabelledPointCapacity) {
    report.truncated = true;
    ++counters_.truncated;
  }
  for (std::uint32_t i = 0; i < n; ++i) {
    const msg::LabelledPoint& p = points.points[i];
    const bool obstacle = p.label == msg::PointLabel::kObstacle;
    if (!obstacle && p.label != msg::PointLabel::kGround &&
        p.label != msg::PointLabel::kShortObstacle)
      continue;
    const PlanarPoint at = to_local(p.x_m, p.y_m);
    TerrainCell* cell = map_->cell_at(at.x_m, at.y_m);
    if (cell == nullptr) {
      ++report.outside;
      continue;
    }
    ++report.points;
    if (obstacle)
      cell->obstacle = saturating_increment(cell->obstacle);
    else
      cell->ground = saturating_increment(cell->ground);
    if (cell->model >= 0 && cell->example != 0) {
      TerrainModel& m = models_.models[static_cast<std::size_t>(cell->model)];
      (obstacle ? m.obstacle : m.ground) += 1.0f;
      cap_labels(m);
    }
    if (points.has_colour != 0)
      cell->samples.add(p.r, p.g, p.b, p.texture, p.contrast);
    // Looked at again at min_points, twice that, four times...: a cell whose first points were
    // mixed (an edge seen from afar) may still become an example as more come in.
    const int labelled = cell->ground + cell->obstacle;
    if (cell->model < 0 && labelled % params_.min_points == 0 &&
        is_power_of_two(labelled / params_.min_points))
      consider_example(*cell, report);
  }
  counters_.points += static_cast<std::uint64_t>(report.points);
  counters_.outside += static_cast<std::uint64_t>(report.outside);
  counters_.examples += static_cast<std::uint64_t>(report.examples);
  counters_.pool_full += static_cast<std::uint64_t>(report.pool_full);
  return report;
}

void TerrainLearner::drive(double x, double y, double yaw) {
  map_->scroll_to(x, y);
  x_ = x;
  y_ = y;
  if (!gate_.should_vote(x, y, params_.footprint))
    return;
  std::array<int, kMaxTerrainModels> under{};
  const int cells_under = mapping::for_each_cell_under(
      *map_, params_.footprint, x, y, yaw, [&](int, int, TerrainCell& cell) {
        if (cell.model >= 0)
          ++under[static_cast<std::size_t>(cell.model)];
      });
  // Each model under enough of the footprint gets its share of the pass: a vehicle in grass
  // teaches the grass models, one brushing past a bush does not teach the bush's.
  for (int m = 0; m < models_.count; ++m) {
    const int cells = under[static_cast<std::size_t>(m)];
    if (cells > 0 && cells >= params_.min_footprint_share * cells_under) {
      models_.models[static_cast<std::size_t>(m)].driven +=
          params_.drive_vote * static_cast<float>(cells) / static_cast<float>(cells_under);
      ++counters_.passes;
    }
  }
}

void TerrainLearner::bump(double x, double y) {
  // Only against an obstacle-class model: the bumper cell lies just ahead of the bumper, most
  // often on the ground at the obstacle's foot, and a bump there charged to the ground's model
  // made every patch of that ground expensive (lime_path: 14 bumps took the grass between the
  // bushes to cost 146). WM's contact source marks the cell itself.
  const TerrainCell* cell = map_->cell_at(x, y);
  if (cell == nullptr || cell->model < 0 ||
      !models_.models[static_cast<std::size_t>(cell->model)].obstacle_class ||
      !bump_gate_.should_vote(x, y, params_.footprint))
    return;
  models_.models[static_cast<std::size_t>(cell->model)].bumped += params_.bump_vote;
  ++counters_.bump_cells;
}

std::uint8_t TerrainLearner::cell_value(const TerrainCell& cell) const {
  // A model comes only from an example, which had min_points labels at least.
  if (cell.model < 0)
    return TerrainCell::kNotSent;
  const auto m = static_cast<std::size_t>(cell.model);
  // What the points alone say, stereo has sent already; SP2 speaks where experience moved it.
  if (cell.sent == TerrainCell::kNotSent && !experience_moved_[m])
    return TerrainCell::kNotSent;
  return model_costs_[m];
}

void TerrainLearner::publish_cell(int col, int row, msg::CostCellBatch& out) {
  TerrainCell* cell = map_->cell(col, row);
  if (cell == nullptr)
    return;
  const std::uint8_t value = cell_value(*cell);
  if (value == TerrainCell::kNotSent)
    return;
  if (cell->sent != TerrainCell::kNotSent && std::abs(value - cell->sent) < params_.send_delta)
    return;
  if (out.count >= msg::kCostCellBatchCapacity) {
    ++counters_.cells_deferred;
    return;
  }
  msg::CostCell& c = out.cells[out.count++];
  c = msg::CostCell{};
  c.x_m = static_cast<float>(map_->cell_center_x(col));
  c.y_m = static_cast<float>(map_->cell_center_y(row));
  c.cost = value;
  const int labelled = cell->ground + cell->obstacle;
  c.evidence = static_cast<std::uint8_t>(std::min(labelled, 255));
  cell->sent = value;
  ++counters_.cells_sent;
}

int TerrainLearner::publish(std::int64_t stamp_ns, msg::CostCellBatch& out) {
  out.stamp_ns = stamp_ns;
  ++out.sequence;
  out.source = msg::CostSource::kTerrainLearning;
  out.frame = msg::MapFrame::kLocal;
  out.count = 0;
  out.dropped = 0;
  for (int m = 0; m < models_.count; ++m) {
    const TerrainModel& model = models_.models[static_cast<std::size_t>(m)];
    const std::uint8_t cost = model_cost(model, params_);
    model_costs_[static_cast<std::size_t>(m)] = cost;
    experience_moved_[static_cast<std::size_t>(m)] =
        std::abs(cost - geometry_cost(model)) >= params_.send_delta;
  }
  // Square rings outward from the vehicle's cell, so that what the follower drives on goes
  // first; drive() keeps the vehicle in the map's centre cell, so half the side plus one ring
  // reaches every cell. Once the batch is full the rest are only counted as deferred.
  int vc = 0, vr = 0;
  if (!map_->world_cell_of(x_, y_, vc, vr))
    return 0;
  publish_cell(vc, vr, out);
  for (int r = 1; r <= kTerrainMapSide / 2 + 1; ++r) {
    for (int i = -r; i < r; ++i) {  // four sides of 2r cells each, corners once
      publish_cell(vc + i, vr - r, out);
      publish_cell(vc + r, vr + i, out);
      publish_cell(vc - i, vr + r, out);
      publish_cell(vc - r, vr - i, out);
    }
  }
  return out.count;
}

void TerrainLearner::clear_map() {
  map_->reset(x_, y_);
}

// --- the saved models ----------------------------------------------------------------------------

namespace {

// Appearance, contrast, class (0 or 1), examples, ground, obstacle, driven, bumped.
constexpr std::size_t kModelFloats = kTerrainFeatureBins + 1 + 1 + 5;
constexpr std::size_t kModelBytes = 4 * kModelFloats;
constexpr std::size_t kHeaderBytes = 4;  // u16 count, u16 reserved
constexpr std::size_t kMaxPayload = kHeaderBytes + kMaxTerrainModels * kModelBytes;

}  // namespace

rcs::SavedResult save_terrain_models(std::string_view path, const TerrainModelSet& set) {
  std::vector<std::byte> buffer(kHeaderBytes + static_cast<std::size_t>(set.count) * kModelBytes);
  rcs::store_le16(buffer.data(), static_cast<std::uint16_t>(set.count));
  rcs::store_le16(buffer.data() + 2, 0);
  std::byte* p = buffer.data() + kHeaderBytes;
  for (int i = 0; i < set.count; ++i) {
    const TerrainModel& m = set.models[static_cast<std::size_t>(i)];
    for (float v : m.appearance.p) {
      rcs::store_le_f32(p, v);
      p += 4;
    }
    const float obstacle_class = m.obstacle_class ? 1.0f : 0.0f;
    for (float v : {m.appearance.contrast, obstacle_class, m.examples, m.ground, m.obstacle,
                    m.driven, m.bumped}) {
      rcs::store_le_f32(p, v);
      p += 4;
    }
  }
  return rcs::save_file(path, rcs::SavedKind::kTerrainModels, kTerrainModelsPayloadVersion, buffer);
}

rcs::SavedResult load_terrain_models(std::string_view path, TerrainModelSet& out) {
  std::vector<std::byte> buffer(kMaxPayload);
  rcs::SavedResult r =
      rcs::load_file(path, rcs::SavedKind::kTerrainModels, kTerrainModelsPayloadVersion, buffer);
  if (!r.ok())
    return r;
  if (r.payload_length < kHeaderBytes)
    return rcs::bad_payload(path, "shorter than its header");
  const int count = rcs::load_le16(buffer.data());
  if (count > kMaxTerrainModels)
    return rcs::bad_payload(path, "more models than the pool holds");
  if (r.payload_length != kHeaderBytes + static_cast<std::size_t>(count) * kModelBytes)
    return rcs::bad_payload(path, "length does not match the model count");
  TerrainModelSet loaded;
  const std::byte* p = buffer.data() + kHeaderBytes;
  for (int i = 0; i < count; ++i) {
    TerrainModel& m = loaded.models[static_cast<std::size_t>(i)];
    for (float& v : m.appearance.p) {
      v = rcs::load_le_f32(p);
      p += 4;
    }
    float obstacle_class = 0.0f;
    for (float* v : {&m.appearance.contrast, &obstacle_class, &m.examples, &m.ground, &m.obstacle,
                     &m.driven, &m.bumped}) {
      *v = rcs::load_le_f32(p);
      p += 4;
      if (!std::isfinite(*v) || *v < 0.0f)
        return rcs::bad_payload(path, "a count is negative or not a number");
    }
    for (float v : m.appearance.p) {
      if (!std::isfinite(v) || v < 0.0f || v > 1.0f)
        return rcs::bad_payload(path, "a histogram bin is outside 0..1");
    }
    if (obstacle_class != 0.0f && obstacle_class != 1.0f)
      return rcs::bad_payload(path, "a model's class is neither ground (0) nor obstacle (1)");
    m.obstacle_class = obstacle_class == 1.0f;
  }
  loaded.count = count;
  out = loaded;
  return r;
}

}  // namespace traverse::perception
