// SP1's colour-model classifier (paper section 3.1.2; DESIGN.md sections 1 and 3): ground models
// learned from the trapezoid in front of the vehicle (with learning mode to pick the most different
// histogram), one background model sampled above the horizon and then from pixels the previous
// result labelled background, P_ground per pixel of the 128 x 96 image, temporal fusion, cost =
// (1 - P_t) * 250, and the costs placed on the flat ground plane as 0.2 m cells in the local frame.
// The constructor allocates everything; process() allocates nothing and throws nothing.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <span>

#include "firmware_like/msg/map_messages.hpp"
#include "firmware_like/msg/pose_messages.hpp"
#include "perception/colour_model/colour_model_config.hpp"
#include "perception/colour_model/ground_projection.hpp"
#include "perception/colour_model/image_reduce.hpp"
#include "perception/colour_model/model_set.hpp"

namespace traverse::perception {

constexpr double kColourCellSizeM = 0.2;

// cost = (1 - P) * 250, rounded to the nearest integer (halves away from zero).
std::uint8_t colour_cost(float p_ground);
// P_t = (w P_{t-1} + c P) / (w + c).
float fuse_probability(float previous, float current, float w, float c);
// w = w + c while below w_max, never above it.
float next_fusion_weight(float w, float c, float w_max);

// Why learning is off this frame (paper: obstacles in the ground region, turning faster than
// 10 degrees per second, not moving). A bit mask.
enum LearningBlock : std::uint8_t {
  kLearningAllowed = 0,
  kBlockedObstacles = 1,
  kBlockedTurning = 2,
  kBlockedStationary = 4,
};

// What the frame's trapezoid histogram did to the ground models.
enum class GroundUpdate : std::uint8_t {
  kNone,               // blocked, no trapezoid, or pool full with replace_when_full off
  kFirstModel,         // no learned model yet: this histogram is the initial ground model
  kUpdated,            // matched a learned model and was fused into it
  kMatchedPrior,       // matched an a priori ground model (which is never changed)
  kLearningStarted,    // no match: learning mode began with this histogram as candidate
  kLearningExtended,   // more different than the candidate: it is the new candidate
  kLearningContinued,  // in learning mode, not more different
  kModelCreated,       // learning mode ended: the candidate became a new model
  kModelReplaced,      // ... replacing the least-used model of a full pool
};
const char* to_string(GroundUpdate update);

struct ColourFrameReport {
  bool ok = false;  // false: the image does not match the configured camera
  std::uint8_t blocked = kLearningAllowed;
  GroundUpdate update = GroundUpdate::kNone;
  int model = -1;          // learned model updated, created or replaced
  double distance = -1.0;  // frame histogram to the nearest ground model (-1: none)
  bool learning = false;   // learning mode after this frame
  int learning_frames_left = 0;
  int trapezoid_pixels = 0;
  int background_samples = 0;
  bool background_from_labels = false;  // sampled where the previous result said background
};

// The paper's test for learning: "projecting obstacles in the world model map into the image".
// Cells of at least `min_cost` (local frame, e.g. WM1's lethal and high-cost cells) are projected
// at their ground point and at their height; true when either lands inside the trapezoid.
bool obstacles_in_trapezoid(const GroundCamera& camera, const RowSpans& trapezoid,
                            const msg::LocalPose& pose, std::span<const msg::CostCell> cells,
                            std::uint8_t min_cost);

// Places one cost per reduced pixel on the ground plane: the ray through the pixel's centre meets
// z = 0 of the vehicle frame, which goes into the local frame with the pose's x, y and yaw. Costs
// of the pixels in one 0.2 m cell are averaged. Cells are emitted nearest rows first, so a full
// batch drops the far ones.
class GroundCellPlacer {
 public:
  // obstacle_cost > 0: a column's run of pixels costing at least this is placed at its lowest
  // pixel's ground point (an upright obstacle), not each pixel at its own.
  GroundCellPlacer(const GroundCamera& camera, double max_range_m,
                   int obstacle_cost = 0);  // allocates

  // Vehicle-frame ground point of reduced pixel (u, v); false when its ray misses the ground.
  bool ground_point(int u, int v, GroundPoint& out) const;

  void place(const std::array<std::uint8_t, kReducedPixels>& costs, const msg::LocalPose& pose,
             msg::CostCellBatch& out);

 private:
  struct Accumulator {
    std::uint32_t sum;
    std::uint16_t count;
  };
  std::unique_ptr<GroundPoint[]> points_;
  std::unique_ptr<bool[]> valid_;
  std::unique_ptr<Accumulator[]> grid_;
  std::unique_ptr<std::uint32_t[]> touched_;
  int side_ = 0;  // grid cells per side around the vehicle
  double max_range_m_ = 0.0;
  int obstacle_cost_ = 0;
  std::array<int, kReducedWidth> run_base_{};  // per column: pixel index of the run's base, or -1
};

class ColourClassifier {
 public:
  explicit ColourClassifier(const ColourModelConfig& config);  // start-up: allocates

  ColourClassifier(const ColourClassifier&) = delete;
  ColourClassifier& operator=(const ColourClassifier&) = delete;

  // One frame: `image` is the full BGR8 image of the configured size. `obstacles_in_trapezoid`
  // says the world model's obstacles project into the ground trapezoid. Writes the colour cost
  // cells (source kColour, frame kLocal) into `out`.
  ColourFrameReport process(const BgrView& image, const msg::LocalPose& pose,
                            bool obstacles_in_trapezoid, std::int64_t stamp_ns,
                            msg::CostCellBatch& out);

  std::uint8_t learning_block(const msg::LocalPose& pose, bool obstacles_in_trapezoid) const;

  // Models may be replaced at start-up (a priori files, the last run's models).
  ModelSet& models() { return models_; }
  const ModelSet& models() const { return models_; }

  const std::array<float, kReducedPixels>& probabilities() const { return fused_; }
  const std::array<std::uint8_t, kReducedPixels>& costs() const { return costs_; }
  bool background_label(int u, int v) const { return labels_[v * kReducedWidth + u] != 0; }
  const ReducedImage& reduced() const { return reduced_; }
  const RowSpans& trapezoid() const { return spans_; }
  const std::array<PixelPoint, 4>& trapezoid_corners() const { return corners_; }
  bool trapezoid_valid() const { return trapezoid_ok_; }
  float fusion_weight() const { return fusion_w_; }
  bool learning() const { return learning_; }
  const ColourModelConfig& config() const { return config_; }
  GroundCellPlacer& placer() { return placer_; }

  // Forgets the fused probabilities and labels (the next frame starts afresh).
  void reset_fusion();

 private:
  void learn_ground(const BgrView& image, ColourFrameReport& report);
  void finish_learning(ColourFrameReport& report);
  void sample_background(const BgrView& image, const msg::LocalPose& pose,
                         ColourFrameReport& report);
  void classify();

  ColourModelConfig config_;
  ModelSet models_;
  RowSpans spans_;
  std::array<PixelPoint, 4> corners_{};
  bool trapezoid_ok_ = false;

  ColourHistogram frame_histogram_;  // scratch
  ColourHistogram candidate_;
  double candidate_distance_ = 0.0;
  bool learning_ = false;
  int learning_left_ = 0;

  ReducedImage reduced_;
  std::array<float, kColourBinCount> bin_probability_{};
  std::array<float, kReducedPixels> fused_{};
  std::array<std::uint8_t, kReducedPixels> costs_{};
  std::array<std::uint8_t, kReducedPixels> labels_{};  // 1: background
  std::array<std::uint16_t, kReducedPixels> background_list_{};
  bool have_labels_ = false;
  float fusion_w_ = 0.0F;

  ColourRandom random_;
  GroundCellPlacer placer_;
  std::uint64_t sequence_ = 0;
};

}  // namespace traverse::perception
