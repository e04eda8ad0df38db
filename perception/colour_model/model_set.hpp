// The colour models of SP1's colour classifier and their files (paper section 3.1.2: multiple
// ground models, one background model, and a priori models "for a path covered in mulch, a path
// covered in white lime, and an orange obstacle"; DESIGN.md sections 3 and 6). Pools are fixed at
// compile time. Learned models are saved at the end of a run and loaded at the next; a priori
// models come from config/color_models/. Both go through firmware_like/rcs/saved_file (versioned,
// checksummed, atomically replaced; a damaged file is refused with its message). Files are
// start-up and shutdown work; ground_probability() is the per-pixel cycle path.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "firmware_like/msg/capacities.hpp"
#include "firmware_like/rcs/saved_file.hpp"
#include "perception/colour_model/colour_histogram.hpp"

namespace traverse::perception {

constexpr int kMaxGroundModels = msg::kMaxGroundModels;  // learned pool
constexpr int kMaxPriorModels = msg::kMaxPriorModels;
constexpr std::size_t kModelNameLength = 24;  // with its terminating NUL

// Saved-file kinds and payload versions of the colour model files (firmware_like/rcs/saved_file).
constexpr auto kSavedKindColourModels = rcs::SavedKind::kColourModels;
constexpr auto kSavedKindColourPrior = rcs::SavedKind::kColourPrior;
constexpr std::uint16_t kColourModelsPayloadVersion = 1;
constexpr std::uint16_t kColourPriorPayloadVersion = 1;

enum class ModelClass : std::uint8_t { kGround = 0, kObstacle = 1 };

// A learned model: a normalised histogram with its fusion weight and how often it was chosen
// (the least-used model is the one replaced when the pool is full).
struct ColourModel {
  ColourHistogram histogram;
  float weight = 0.0F;
  std::uint32_t uses = 0;
};

// A model read from a file, never updated: ground (mulch, lime) or obstacle (orange fence).
struct PriorModel {
  std::array<char, kModelNameLength> name{};
  ModelClass model_class = ModelClass::kGround;
  std::uint32_t samples = 0;  // pixels it was built from
  ColourHistogram histogram;
};

struct ModelSet {
  std::array<ColourModel, kMaxGroundModels> ground{};
  int ground_count = 0;
  ColourModel background;
  std::array<PriorModel, kMaxPriorModels> priors{};
  int prior_count = 0;
};

// P_ground = N_ground / (N_ground + N_background) for a pixel of colour (r, g), the largest over
// the learned and a priori ground models. An a priori obstacle model counts as background where
// it is larger than the background model. `unknown` when no model has the colour.
float ground_probability(const ModelSet& models, std::uint8_t r, std::uint8_t g, float unknown);
// The same for one ground histogram against the background count of a bin.
float ground_probability_bin(float n_ground, float n_background, float unknown);

// Learned ground models and the background model (a priori models are not saved: they are read
// from their own files at every start).
rcs::SavedResult save_model_set(std::string_view path, const ModelSet& models);
// On success replaces out's learned and background models; priors stay. On failure out is
// unchanged and the result names the file and the reason.
rcs::SavedResult load_model_set(std::string_view path, ModelSet& out);

rcs::SavedResult save_prior_model(std::string_view path, const PriorModel& model);
rcs::SavedResult load_prior_model(std::string_view path, PriorModel& out);

// A small deterministic generator (splitmix64) for background sampling and synthetic samples:
// the same sequence on every board.
class ColourRandom {
 public:
  explicit ColourRandom(std::uint64_t seed = 1) : state_(seed) {}
  std::uint64_t next();
  // Uniform in [0, n), n > 0.
  std::uint32_t below(std::uint32_t n) { return static_cast<std::uint32_t>(next() % n); }

 private:
  std::uint64_t state_;
};

// An a priori model from synthetic samples around a mean colour: each sample adds a brightness
// offset and a per-channel offset, each the sum of four uniform integers in [-spread, spread]
// (an integer approximation of a Gaussian, so files are identical on every board).
PriorModel make_synthetic_prior(std::string_view name, ModelClass model_class, int b, int g, int r,
                                int spread, std::uint32_t samples, std::uint64_t seed);

}  // namespace traverse::perception
