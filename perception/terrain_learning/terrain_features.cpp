#include "perception/terrain_learning/terrain_features.hpp"

namespace traverse::perception {

int ratio_bin(int a, int b) {
  const int sum = a + b;
  if (sum <= 0)
    return kTerrainBins / 2;
  const int bin = kTerrainBins * a / sum;
  return bin < kTerrainBins ? bin : kTerrainBins - 1;
}

int intensity_bin(int r, int g, int b) {
  return ((r + g + b) / 3) / (256 / kTerrainBins);
}

int texture_bin(int lbp) {
  return (lbp & 0xff) / (256 / kTerrainBins);
}

bool TerrainSamples::add(std::uint8_t r, std::uint8_t g, std::uint8_t b, std::uint8_t lbp,
                         std::uint8_t contrast) {
  if (full())
    return false;
  const int at[kTerrainHistograms] = {ratio_bin(r, g), ratio_bin(r, b), ratio_bin(g, b),
                                      intensity_bin(r, g, b), texture_bin(lbp)};
  for (int h = 0; h < kTerrainHistograms; ++h)
    ++bins[static_cast<std::size_t>(h * kTerrainBins + at[h])];
  ++count;
  contrast_sum = static_cast<std::uint16_t>(contrast_sum + contrast);
  return true;
}

TerrainFeatures normalise(const TerrainSamples& samples) {
  TerrainFeatures f;
  if (samples.count == 0)
    return f;
  const float n = static_cast<float>(samples.count);
  for (int i = 0; i < kTerrainFeatureBins; ++i)
    f.p[static_cast<std::size_t>(i)] =
        static_cast<float>(samples.bins[static_cast<std::size_t>(i)]) / n;
  f.contrast = static_cast<float>(samples.contrast_sum) / (255.0f * n);
  return f;
}

float feature_distance(const TerrainFeatures& a, const TerrainFeatures& b,
                       const FeatureWeights& w) {
  const float weights[kTerrainHistograms] = {w.colour, w.colour, w.colour, w.intensity, w.texture};
  float total = 0.0f;
  for (int h = 0; h < kTerrainHistograms; ++h) {
    float ssd = 0.0f;
    for (int i = h * kTerrainBins; i < (h + 1) * kTerrainBins; ++i) {
      const float d = a.p[static_cast<std::size_t>(i)] - b.p[static_cast<std::size_t>(i)];
      ssd += d * d;
    }
    total += weights[h] * ssd;
  }
  const float dc = a.contrast - b.contrast;
  return total + w.contrast * dc * dc;
}

void blend_into(TerrainFeatures& into, const TerrainFeatures& add, float weight) {
  const float k = 1.0f / (weight + 1.0f);
  for (std::size_t i = 0; i < into.p.size(); ++i)
    into.p[i] += (add.p[i] - into.p[i]) * k;
  into.contrast += (add.contrast - into.contrast) * k;
}

}  // namespace traverse::perception
