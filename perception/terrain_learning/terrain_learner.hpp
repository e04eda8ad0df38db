// SP2 terrain learning (paper section 3.2; DESIGN.md sections 1 and 3): learns which terrain is
// traversable from the labelled 3D points SP1 sends up and from the vehicle's own experience, and
// turns it into traversability cells for WM1 and WM2.
//
// A 40 m x 40 m map of 0.2 m cells (200 x 200, local frame) scrolls under the vehicle. Every
// GROUND or OBSTACLE point (short obstacles count as ground: the vehicle drives over them) lands
// in its cell, which counts the labels and keeps the appearance of its first points
// (TerrainSamples). A cell with enough points, 95 % of them one label, becomes an example: it
// joins the nearest model when close enough, otherwise it founds a new one. A model's
// traversability is its points' obstacle share, N_OBSTACLE / (N_GROUND + N_OBSTACLE), moved
// towards what the vehicle itself found (learning by experience): passes of the footprint over
// the model's terrain count for it, bumper hits against it count against it. Each cycle the cells
// whose value changed go out, each carrying its model's traversability (so what was learnt in one
// place reaches every region that looks alike), but only once experience has moved that model's
// cost by send_delta from its points' share: what the points alone say, stereo reports already
// (SP2 at a weight above stereo's, sending that too, made thin obstacles seen edge-on passable:
// docs/terrain-learning.md). A cell without a model sends nothing.
//
// Models are kept between runs (save_terrain_models / load_terrain_models). The constructor
// allocates the map; nothing after it allocates or throws.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <string_view>

#include "firmware_like/msg/capacities.hpp"
#include "firmware_like/msg/map_messages.hpp"
#include "firmware_like/msg/perception_messages.hpp"
#include "firmware_like/rcs/saved_file.hpp"
#include "mapping/grid/footprint.hpp"
#include "mapping/grid/scrolling_grid.hpp"
#include "perception/terrain_learning/terrain_features.hpp"

namespace traverse::perception {

inline constexpr int kTerrainMapSide = 200;
inline constexpr double kTerrainCellM = 0.2;
inline constexpr int kMaxTerrainModels = msg::kMaxTerrainModels;
static_assert(kMaxTerrainModels <= 127, "TerrainCell::model is an int8");
// A model's label counts are halved together once their sum passes this: the share is kept and
// a float still counts single points (it stops at 2^24).
inline constexpr float kModelLabelCap = 1.0e6f;

struct TerrainLearnerParams {
  int min_points = 32;              // labelled points (and colour samples) before a cell counts
  double purity = 0.95;             // share of one label for a cell to be an example
  float match_distance = 1.0f;      // an example nearer than this to a model joins it
  float model_weight_max = 200.0f;  // a model follows a new example with at least 1/(this + 1)
  FeatureWeights weights;
  // Learning by experience.
  mapping::Footprint footprint{0.9, 0.7, 0.3};  // passes counted every min_travel_m
  double min_footprint_share = 0.25;  // a model is driven over when it has this share of the
                                      // footprint's cells (not a corner clipped)
  float drive_vote = 1.0f;            // per pass, times the model's share of the footprint
  // Against the obstacle-class model of a bumper cell; one per footprint.min_travel_m of bumper
  // cells, so a bumper held against one spot (SPc reports it every cycle) counts once.
  float bump_vote = 10.0f;
  float experience_scale = 20.0f;  // votes at which experience weighs as much as geometry
  float max_trust = 0.8f;          // experience never outweighs geometry by more than this
  // Learning is off while turning faster than this or moving slower (paper, step 1).
  double max_turn_rate_rad_s = 0.1745;  // 10 degrees per second
  double min_speed_mps = 0.05;
  // A cell goes out again once its value moved this far (0..250), and a model's cells go out at
  // all once experience moved its cost this far from its points' share.
  int send_delta = 8;
};

// Why a set of params is refused (nullptr: fine). The config loader names the key.
const char* check_terrain_params(const TerrainLearnerParams& p);

struct TerrainModel {
  TerrainFeatures appearance;
  // Founded by an OBSTACLE example (else GROUND), for good: only examples of its class join it,
  // even once later views of its cells have labelled them mostly the other way.
  bool obstacle_class = false;
  float examples = 0.0f;  // cells merged (capped at model_weight_max for blending)
  float ground = 0.0f;    // GROUND points of its example cells
  float obstacle = 0.0f;  // OBSTACLE points
  float driven = 0.0f;    // experience votes for (footprint passes)
  float bumped = 0.0f;    // and against (bumper hits)
};

// Traversability cost 0..250 of a model (see the header comment), and what its points alone say.
std::uint8_t model_cost(const TerrainModel& m, const TerrainLearnerParams& p);
std::uint8_t geometry_cost(const TerrainModel& m);

struct TerrainModelSet {
  std::array<TerrainModel, kMaxTerrainModels> models{};
  int count = 0;
};

struct TerrainCell {
  TerrainSamples samples;
  std::uint16_t ground = 0;  // saturating label counts
  std::uint16_t obstacle = 0;
  std::int8_t model = -1;        // -1: none yet
  std::uint8_t sent = kNotSent;  // the value last sent
  std::uint8_t example = 0;      // 1: its points count in its model's labels
  static constexpr std::uint8_t kNotSent = 255;
};
// 200 x 200 of them: 2.1 MB, as docs/terrain-learning.md says.
static_assert(sizeof(TerrainCell) == 52, "TerrainCell grew: check the memory budget");

struct TerrainFrameReport {
  bool learned = false;  // false: turning, stationary, or no pose
  int points = 0;        // GROUND / OBSTACLE points placed in the map
  int outside = 0;       // beyond the map or not finite
  int examples = 0;      // cells that became examples this frame
  int new_models = 0;
  int pool_full = 0;       // examples that matched no model while the pool was full (each attempt)
  bool truncated = false;  // the message claimed more points than it holds
};

struct TerrainCounters {
  std::uint64_t frames = 0;
  std::uint64_t frames_not_learned = 0;
  std::uint64_t points = 0;
  std::uint64_t outside = 0;
  std::uint64_t truncated = 0;  // messages claiming more points than they hold
  std::uint64_t examples = 0;
  std::uint64_t pool_full = 0;
  std::uint64_t passes = 0;      // footprint passes credited to a model
  std::uint64_t bump_cells = 0;  // bumper cells credited against a model
  std::uint64_t cells_sent = 0;
  std::uint64_t cells_deferred = 0;  // changed cells left for the next cycle (batch full)
};

class TerrainLearner {
 public:
  using Map = mapping::ScrollingGrid<TerrainCell, kTerrainMapSide>;

  // `params` must pass check_terrain_params.
  explicit TerrainLearner(const TerrainLearnerParams& params);

  // Learns from one eye's labelled points of one frame (placed with the batch's pose); `moving`
  // says whether the vehicle was moving straight enough for learning (speed and turn rate).
  TerrainFrameReport learn(const msg::LabelledPoints& points, bool moving);
  // The vehicle at (x, y, yaw) in the local frame: a footprint pass (when it has moved
  // footprint.min_travel_m since the last) for each model under at least min_footprint_share of
  // its footprint. Also keeps the map centred on it.
  void drive(double x, double y, double yaw);
  // A bumper cell reported at (x, y): counted against the model of that cell when it is an
  // obstacle-class model and the last counted bumper cell is footprint.min_travel_m away or more.
  void bump(double x, double y);
  // The cells whose value moved by send_delta or more since they last went out into `out`
  // (source terrain learning, local frame), in square rings outward from the vehicle's cell; what
  // does not fit waits for the next call.
  int publish(std::int64_t stamp_ns, msg::CostCellBatch& out);
  // Forgets the map (the models stay).
  void clear_map();

  const TerrainModelSet& models() const { return models_; }
  TerrainModelSet& models() { return models_; }
  const TerrainCounters& counters() const { return counters_; }
  const Map& map() const { return *map_; }
  const TerrainLearnerParams& params() const { return params_; }
  // The value a cell sends (cost 0..250, its model's), or TerrainCell::kNotSent: no model, or
  // (never sent yet) a model whose cost experience had not moved by send_delta at the last
  // publish().
  std::uint8_t cell_value(const TerrainCell& cell) const;

 private:
  void consider_example(TerrainCell& cell, TerrainFrameReport& report);
  // Sends the cell when its value moved by send_delta (counted as deferred when `out` is full).
  void publish_cell(int col, int row, msg::CostCellBatch& out);

  TerrainLearnerParams params_;
  std::unique_ptr<Map> map_;
  TerrainModelSet models_;
  std::array<std::uint8_t, kMaxTerrainModels> model_costs_{};  // this cycle's model_cost values
  // This cycle: model_cost is send_delta or more from geometry_cost.
  std::array<bool, kMaxTerrainModels> experience_moved_{};
  mapping::FootprintGate gate_;
  mapping::FootprintGate bump_gate_;
  double x_ = 0.0, y_ = 0.0;  // the vehicle, for publish's order
  TerrainCounters counters_;
};

// Saved file (rcs saved-file format, kind kTerrainModels): the models' appearance, label counts
// and experience. Start-up / shut-down code. On failure `out` is unchanged.
constexpr std::uint16_t kTerrainModelsPayloadVersion = 1;  // the payload layout saved here
rcs::SavedResult save_terrain_models(std::string_view path, const TerrainModelSet& models);
rcs::SavedResult load_terrain_models(std::string_view path, TerrainModelSet& out);

}  // namespace traverse::perception
