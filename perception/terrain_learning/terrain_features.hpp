// The appearance of a terrain region as SP2 learns it (paper section 3.2; DESIGN.md section 3):
// three 8-bin colour-ratio histograms (R/G, R/B, G/B), an 8-bin intensity histogram, an 8-bin
// Local Binary Pattern texture histogram and a contrast value. A map cell accumulates the counts
// of the points that fall in it (TerrainSamples); a model holds their normalised form
// (TerrainFeatures), and the two are compared by a weighted sum of squared differences.
// Plain values; nothing here allocates.
#pragma once

#include <array>
#include <cstdint>

namespace traverse::perception {

inline constexpr int kTerrainBins = 8;
inline constexpr int kTerrainHistograms = 5;  // R/G, R/B, G/B, intensity, texture
inline constexpr int kTerrainFeatureBins = kTerrainBins * kTerrainHistograms;
// A cell's appearance is taken from its first points only: enough for the histograms, and the
// counts then fit a byte each (the label counts go on; see TerrainCell).
inline constexpr int kTerrainMaxSamples = 255;

enum TerrainHistogram : int {
  kRatioRedGreen = 0,
  kRatioRedBlue = 1,
  kRatioGreenBlue = 2,
  kIntensity = 3,
  kTexture = 4,
};

// The bin of the ratio a / b: a / (a + b), which grows with a / b and stays in [0, 1] even for
// black pixels, cut into 8 equal parts (a = b is the boundary of bins 3 and 4; 0 / 0 counts as 1).
int ratio_bin(int a, int b);
// Intensity (R + G + B) / 3 and the LBP code, each 0..255, in 32-wide bins.
int intensity_bin(int r, int g, int b);
int texture_bin(int lbp);

// One map cell's samples: bin counts per histogram (each histogram counts every sample once), the
// number of samples and the sum of their contrasts (0..255 each).
struct TerrainSamples {
  std::array<std::uint8_t, kTerrainFeatureBins> bins{};
  std::uint8_t count = 0;
  std::uint16_t contrast_sum = 0;

  bool full() const { return count >= kTerrainMaxSamples; }
  // False (and nothing counted) once full.
  bool add(std::uint8_t r, std::uint8_t g, std::uint8_t b, std::uint8_t lbp, std::uint8_t contrast);
};
static_assert(kTerrainMaxSamples * 255 <= 65535, "contrast_sum must not overflow");

// Normalised: each histogram sums to 1 (all 0 without samples), contrast in [0, 1].
struct TerrainFeatures {
  std::array<float, kTerrainFeatureBins> p{};
  float contrast = 0.0f;
};

TerrainFeatures normalise(const TerrainSamples& samples);

// How much each part counts in the distance; the histograms' squared differences are summed per
// histogram (each at most 2), the contrast's is one number (at most 1).
struct FeatureWeights {
  float colour = 1.0f;      // each of the three ratio histograms
  float intensity = 0.25f;  // less: shade, sun and range change these
  float texture = 0.25f;
  float contrast = 0.25f;
};

// Weighted sum of squared differences (paper: "a weighted sum of the squared difference of the
// elements of the model and the cell").
float feature_distance(const TerrainFeatures& a, const TerrainFeatures& b, const FeatureWeights& w);

// into = (into * weight + add) / (weight + 1): a model absorbing one more cell.
void blend_into(TerrainFeatures& into, const TerrainFeatures& add, float weight);

}  // namespace traverse::perception
