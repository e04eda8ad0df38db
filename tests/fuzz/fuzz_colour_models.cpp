// Fuzzes the colour-model loaders (perception/colour_model/model_set; SP1's learned models and the
// a priori models of config/color_models/) with any bytes as the file, raw and framed so that
// their checksums match (fuzz_support.hpp). A refusal names the file and leaves the models as they
// were; an accepted set holds finite, non-negative weights and normalised histograms whose ground
// probabilities lie in 0..1, and saving it then loading the result gives the same models.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>

#include "perception/colour_model/model_set.hpp"
#include "tests/fuzz/fuzz_support.hpp"

namespace {

namespace perception = traverse::perception;
using traverse::fuzz::ScratchFile;

constexpr float kUnknown = -1.0F;

bool same_bits(const perception::ColourHistogram& a, const perception::ColourHistogram& b) {
  return std::memcmp(a.bins().data(), b.bins().data(), sizeof(float) * a.bins().size()) == 0;
}

void require_normalised(const perception::ColourHistogram& h, bool may_be_empty) {
  double sum = 0.0;
  for (const float v : h.bins()) {
    TRAVERSE_FUZZ_REQUIRE(std::isfinite(v) && v >= 0.0F);
    sum += v;
  }
  TRAVERSE_FUZZ_REQUIRE(std::fabs(sum - 1.0) < 1e-3 || (may_be_empty && sum == 0.0));
}

void require_probabilities(const perception::ModelSet& models) {
  for (int r = 0; r < 256; r += 15) {
    for (int g = 0; g < 256; g += 15) {
      const float p = perception::ground_probability(models, static_cast<std::uint8_t>(r),
                                                     static_cast<std::uint8_t>(g), kUnknown);
      TRAVERSE_FUZZ_REQUIRE(p == kUnknown || (p >= 0.0F && p <= 1.0F));
    }
  }
}

void check_model_set(const ScratchFile& file, const ScratchFile& resaved) {
  static perception::ModelSet before;
  static perception::ModelSet models;
  static perception::ModelSet reloaded;
  models = before;
  const traverse::rcs::SavedResult r = perception::load_model_set(file.path(), models);
  if (!r.ok()) {
    traverse::fuzz::require_named_refusal(r, file.path());
    TRAVERSE_FUZZ_REQUIRE(models.ground_count == 0 && models.background.weight == 0.0F);
    return;
  }
  TRAVERSE_FUZZ_REQUIRE(models.ground_count >= 0 &&
                        models.ground_count <= perception::kMaxGroundModels);
  TRAVERSE_FUZZ_REQUIRE(std::isfinite(models.background.weight) &&
                        models.background.weight >= 0.0F);
  require_normalised(models.background.histogram, true);
  for (int i = 0; i < models.ground_count; ++i) {
    TRAVERSE_FUZZ_REQUIRE(std::isfinite(models.ground[i].weight) &&
                          models.ground[i].weight >= 0.0F);
    require_normalised(models.ground[i].histogram, false);
  }
  require_probabilities(models);
  TRAVERSE_FUZZ_REQUIRE(perception::save_model_set(resaved.path(), models).ok());
  reloaded = before;
  TRAVERSE_FUZZ_REQUIRE(perception::load_model_set(resaved.path(), reloaded).ok());
  TRAVERSE_FUZZ_REQUIRE(reloaded.ground_count == models.ground_count);
  TRAVERSE_FUZZ_REQUIRE(reloaded.background.weight == models.background.weight);
  TRAVERSE_FUZZ_REQUIRE(same_bits(reloaded.background.histogram, models.background.histogram));
  for (int i = 0; i < models.ground_count; ++i) {
    TRAVERSE_FUZZ_REQUIRE(reloaded.ground[i].weight == models.ground[i].weight);
    TRAVERSE_FUZZ_REQUIRE(reloaded.ground[i].uses == models.ground[i].uses);
    TRAVERSE_FUZZ_REQUIRE(same_bits(reloaded.ground[i].histogram, models.ground[i].histogram));
  }
}

void check_prior(const ScratchFile& file, const ScratchFile& resaved) {
  perception::PriorModel prior;
  const traverse::rcs::SavedResult r = perception::load_prior_model(file.path(), prior);
  if (!r.ok()) {
    traverse::fuzz::require_named_refusal(r, file.path());
    TRAVERSE_FUZZ_REQUIRE(prior.name[0] == '\0' && prior.samples == 0);
    return;
  }
  const std::size_t name_length = ::strnlen(prior.name.data(), prior.name.size());
  TRAVERSE_FUZZ_REQUIRE(name_length > 0 && name_length < prior.name.size());
  TRAVERSE_FUZZ_REQUIRE(prior.model_class == perception::ModelClass::kGround ||
                        prior.model_class == perception::ModelClass::kObstacle);
  require_normalised(prior.histogram, false);
  perception::ModelSet models;
  models.priors[0] = prior;
  models.prior_count = 1;
  require_probabilities(models);
  TRAVERSE_FUZZ_REQUIRE(perception::save_prior_model(resaved.path(), prior).ok());
  perception::PriorModel reloaded;
  TRAVERSE_FUZZ_REQUIRE(perception::load_prior_model(resaved.path(), reloaded).ok());
  TRAVERSE_FUZZ_REQUIRE(std::strcmp(reloaded.name.data(), prior.name.data()) == 0);
  TRAVERSE_FUZZ_REQUIRE(reloaded.model_class == prior.model_class &&
                        reloaded.samples == prior.samples);
  TRAVERSE_FUZZ_REQUIRE(same_bits(reloaded.histogram, prior.histogram));
}

void check(std::span<const std::uint8_t> file_bytes, bool prior) {
  static const ScratchFile file("colour_models");
  static const ScratchFile resaved("colour_models_again");
  file.write(file_bytes);
  if (prior)
    check_prior(file, resaved);
  else
    check_model_set(file, resaved);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::span<const std::uint8_t> input(data, size);
  for (const bool prior : {false, true}) {
    check(input, prior);
    const std::string framed = traverse::fuzz::framed(
        input, prior ? perception::kSavedKindColourPrior : perception::kSavedKindColourModels,
        prior ? perception::kColourPriorPayloadVersion : perception::kColourModelsPayloadVersion);
    check(traverse::fuzz::as_span(framed), prior);
  }
  return 0;
}
