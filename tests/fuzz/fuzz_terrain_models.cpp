// Fuzzes the terrain-model loader (perception/terrain_learning; SP2's models kept between runs)
// with any bytes as the file, raw and framed so that their checksums match (fuzz_support.hpp). A
// refusal names the file and leaves the models as they were; an accepted set holds finite,
// non-negative counts and histogram bins in 0..1, gives costs in 0..250, and saving it then
// loading the result gives the same models.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>

#include "perception/terrain_learning/terrain_learner.hpp"
#include "tests/fuzz/fuzz_support.hpp"

namespace {

namespace perception = traverse::perception;
using traverse::fuzz::ScratchFile;

bool same_model(const perception::TerrainModel& a, const perception::TerrainModel& b) {
  return a.appearance.p == b.appearance.p && a.appearance.contrast == b.appearance.contrast &&
         a.obstacle_class == b.obstacle_class && a.examples == b.examples && a.ground == b.ground &&
         a.obstacle == b.obstacle && a.driven == b.driven && a.bumped == b.bumped;
}

void check(std::span<const std::uint8_t> file_bytes) {
  static const ScratchFile file("terrain_models");
  static const ScratchFile resaved("terrain_models_again");
  static perception::TerrainModelSet models;
  static perception::TerrainModelSet reloaded;
  static const perception::TerrainLearnerParams params;
  file.write(file_bytes);
  models = {};
  const traverse::rcs::SavedResult r = perception::load_terrain_models(file.path(), models);
  if (!r.ok()) {
    traverse::fuzz::require_named_refusal(r, file.path());
    TRAVERSE_FUZZ_REQUIRE(models.count == 0);
    return;
  }
  TRAVERSE_FUZZ_REQUIRE(models.count >= 0 && models.count <= perception::kMaxTerrainModels);
  for (int i = 0; i < models.count; ++i) {
    const perception::TerrainModel& m = models.models[static_cast<std::size_t>(i)];
    for (const float v : m.appearance.p)
      TRAVERSE_FUZZ_REQUIRE(std::isfinite(v) && v >= 0.0F && v <= 1.0F);
    for (const float v :
         {m.appearance.contrast, m.examples, m.ground, m.obstacle, m.driven, m.bumped})
      TRAVERSE_FUZZ_REQUIRE(std::isfinite(v) && v >= 0.0F);
    TRAVERSE_FUZZ_REQUIRE(perception::model_cost(m, params) <= 250);
    TRAVERSE_FUZZ_REQUIRE(perception::geometry_cost(m) <= 250);
  }
  TRAVERSE_FUZZ_REQUIRE(perception::save_terrain_models(resaved.path(), models).ok());
  reloaded = {};
  TRAVERSE_FUZZ_REQUIRE(perception::load_terrain_models(resaved.path(), reloaded).ok());
  TRAVERSE_FUZZ_REQUIRE(reloaded.count == models.count);
  for (int i = 0; i < models.count; ++i) {
    const auto k = static_cast<std::size_t>(i);
    TRAVERSE_FUZZ_REQUIRE(same_model(reloaded.models[k], models.models[k]));
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::span<const std::uint8_t> input(data, size);
  check(input);
  const std::string framed = traverse::fuzz::framed(input, traverse::rcs::SavedKind::kTerrainModels,
                                                    1);  // kTerrainModelsPayloadVersion
  check(traverse::fuzz::as_span(framed));
  return 0;
}
