#include "perception/colour_model/model_set.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <vector>

#include "firmware_like/rcs/wire.hpp"

namespace traverse::perception {

namespace {

constexpr std::size_t kHistogramBytes = 4 * kColourBinCount;
constexpr std::size_t kSetHeaderBytes = 8;  // u16 ground count, u16 reserved, f32 bg weight
constexpr std::size_t kModelBytes = 8 + kHistogramBytes;  // f32 weight, u32 uses, bins
constexpr std::size_t kSetMaxBytes =
    kSetHeaderBytes + kHistogramBytes + kMaxGroundModels * kModelBytes;
constexpr std::size_t kPriorBytes =
    kModelNameLength + 8 + kHistogramBytes;  // name, class+pad, samples

void put_histogram(std::byte* p, const ColourHistogram& h) {
  for (int i = 0; i < kColourBinCount; ++i)
    rcs::store_le_f32(p + 4 * i, h[i]);
}

// Bins must be finite and non-negative, summing to 1 (or 0 when `may_be_empty`).
bool get_histogram(const std::byte* p, bool may_be_empty, ColourHistogram& h) {
  double sum = 0.0;
  for (int i = 0; i < kColourBinCount; ++i) {
    const float v = rcs::load_le_f32(p + 4 * i);
    if (!std::isfinite(v) || v < 0.0F)
      return false;
    h[i] = v;
    sum += v;
  }
  return std::fabs(sum - 1.0) < 1e-3 || (may_be_empty && sum == 0.0);
}

}  // namespace

float ground_probability_bin(float n_ground, float n_background, float unknown) {
  const float sum = n_ground + n_background;
  return sum > 0.0F ? n_ground / sum : unknown;
}

float ground_probability(const ModelSet& models, std::uint8_t r, std::uint8_t g, float unknown) {
  const int bin = colour_bin(r, g);
  float n_background = models.background.histogram[bin];
  for (int i = 0; i < models.prior_count; ++i) {
    if (models.priors[i].model_class == ModelClass::kObstacle)
      n_background = std::max(n_background, models.priors[i].histogram[bin]);
  }
  bool any = false;
  float best = 0.0F;
  auto consider = [&](float n_ground) {
    if (n_ground + n_background > 0.0F) {
      best = std::max(best, n_ground / (n_ground + n_background));
      any = true;
    }
  };
  for (int i = 0; i < models.ground_count; ++i)
    consider(models.ground[i].histogram[bin]);
  for (int i = 0; i < models.prior_count; ++i) {
    if (models.priors[i].model_class == ModelClass::kGround)
      consider(models.priors[i].histogram[bin]);
  }
  if (!any && n_background > 0.0F)
    return 0.0F;  // no ground model at all, and the background knows this colour
  return any ? best : unknown;
}

rcs::SavedResult save_model_set(std::string_view path, const ModelSet& models) {
  std::vector<std::byte> buffer(kSetHeaderBytes + kHistogramBytes +
                                static_cast<std::size_t>(models.ground_count) * kModelBytes);
  std::byte* p = buffer.data();
  rcs::store_le16(p, static_cast<std::uint16_t>(models.ground_count));
  rcs::store_le16(p + 2, 0);
  rcs::store_le_f32(p + 4, models.background.weight);
  put_histogram(p + kSetHeaderBytes, models.background.histogram);
  p += kSetHeaderBytes + kHistogramBytes;
  for (int i = 0; i < models.ground_count; ++i, p += kModelBytes) {
    rcs::store_le_f32(p, models.ground[i].weight);
    rcs::store_le32(p + 4, models.ground[i].uses);
    put_histogram(p + 8, models.ground[i].histogram);
  }
  return rcs::save_file(path, kSavedKindColourModels, kColourModelsPayloadVersion, buffer);
}

rcs::SavedResult load_model_set(std::string_view path, ModelSet& out) {
  std::vector<std::byte> buffer(kSetMaxBytes);
  rcs::SavedResult r =
      rcs::load_file(path, kSavedKindColourModels, kColourModelsPayloadVersion, buffer);
  if (!r.ok())
    return r;
  if (r.payload_length < kSetHeaderBytes + kHistogramBytes)
    return rcs::bad_payload(path, "shorter than the background model");
  const std::byte* p = buffer.data();
  const int count = rcs::load_le16(p);
  if (count > kMaxGroundModels)
    return rcs::bad_payload(path, "more ground models than the pool holds");
  if (r.payload_length != kSetHeaderBytes + kHistogramBytes + count * kModelBytes)
    return rcs::bad_payload(path, "length does not match the model count");
  ModelSet loaded = out;
  loaded.background.weight = rcs::load_le_f32(p + 4);
  loaded.background.uses = 0;
  if (!std::isfinite(loaded.background.weight) || loaded.background.weight < 0.0F ||
      !get_histogram(p + kSetHeaderBytes, true, loaded.background.histogram)) {
    return rcs::bad_payload(path, "background histogram");
  }
  p += kSetHeaderBytes + kHistogramBytes;
  for (int i = 0; i < count; ++i, p += kModelBytes) {
    ColourModel& m = loaded.ground[i];
    m.weight = rcs::load_le_f32(p);
    m.uses = rcs::load_le32(p + 4);
    if (!std::isfinite(m.weight) || m.weight < 0.0F || !get_histogram(p + 8, false, m.histogram))
      return rcs::bad_payload(path, "ground histogram");
  }
  loaded.ground_count = count;
  out = loaded;
  return r;
}

rcs::SavedResult save_prior_model(std::string_view path, const PriorModel& model) {
  std::array<std::byte, kPriorBytes> buffer{};
  std::memcpy(buffer.data(), model.name.data(), kModelNameLength);
  buffer[kModelNameLength - 1] = std::byte{0};
  buffer[kModelNameLength] = static_cast<std::byte>(model.model_class);
  rcs::store_le32(&buffer[kModelNameLength + 4], model.samples);
  put_histogram(&buffer[kModelNameLength + 8], model.histogram);
  return rcs::save_file(path, kSavedKindColourPrior, kColourPriorPayloadVersion, buffer);
}

rcs::SavedResult load_prior_model(std::string_view path, PriorModel& out) {
  std::array<std::byte, kPriorBytes> buffer{};
  rcs::SavedResult r =
      rcs::load_file(path, kSavedKindColourPrior, kColourPriorPayloadVersion, buffer);
  if (!r.ok())
    return r;
  if (r.payload_length != kPriorBytes)
    return rcs::bad_payload(path, "wrong length for an a priori model");
  PriorModel loaded;
  std::memcpy(loaded.name.data(), buffer.data(), kModelNameLength);
  if (loaded.name[kModelNameLength - 1] != '\0' || loaded.name[0] == '\0')
    return rcs::bad_payload(path, "name not terminated or empty");
  const auto cls = static_cast<std::uint8_t>(buffer[kModelNameLength]);
  if (cls > static_cast<std::uint8_t>(ModelClass::kObstacle))
    return rcs::bad_payload(path, "unknown model class");
  loaded.model_class = static_cast<ModelClass>(cls);
  loaded.samples = rcs::load_le32(&buffer[kModelNameLength + 4]);
  if (!get_histogram(&buffer[kModelNameLength + 8], false, loaded.histogram))
    return rcs::bad_payload(path, "histogram");
  out = loaded;
  return r;
}

std::uint64_t ColourRandom::next() {
  std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

PriorModel make_synthetic_prior(std::string_view name, ModelClass model_class, int b, int g, int r,
                                int spread, std::uint32_t samples, std::uint64_t seed) {
  PriorModel model;
  const std::size_t n = std::min(name.size(), kModelNameLength - 1);
  std::memcpy(model.name.data(), name.data(), n);
  model.model_class = model_class;
  model.samples = samples;
  ColourRandom random(seed);
  const auto width = static_cast<std::uint32_t>(2 * spread + 1);
  auto noise = [&] {
    int sum = 0;
    for (int k = 0; k < 4; ++k)
      sum += static_cast<int>(random.below(width)) - spread;
    return sum / 2;
  };
  (void)b;  // blue does not enter the R-G histogram; kept so callers give the whole colour
  auto clamp8 = [](int v) { return static_cast<std::uint8_t>(std::clamp(v, 0, 255)); };
  for (std::uint32_t i = 0; i < samples; ++i) {
    const int brightness = noise();
    // Separate statements: the order of argument evaluation is unspecified (and does differ
    // between the x86-64 and aarch64 compilers), and the files must be the same everywhere.
    const int red = r + brightness + noise();
    const int green = g + brightness + noise();
    model.histogram.add(clamp8(red), clamp8(green));
  }
  model.histogram.normalise();
  return model;
}

}  // namespace traverse::perception
