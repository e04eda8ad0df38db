// SP2's terrain features (paper section 3.2): the bins of colour ratios, intensity and texture,
// a cell's samples and their normalised form, and the weighted distance, with known answers.
#include "perception/terrain_learning/terrain_features.hpp"

#include <gtest/gtest.h>

namespace traverse::perception {
namespace {

TEST(TerrainBins, RatiosIntensityAndTexture) {
  EXPECT_EQ(ratio_bin(0, 0), 4);      // black: no ratio, the middle
  EXPECT_EQ(ratio_bin(100, 100), 4);  // a / (a + b) = 0.5: bins 3 | 4
  EXPECT_EQ(ratio_bin(70, 120), 2);   // 8 * 70 / 190 = 2.9
  EXPECT_EQ(ratio_bin(120, 140), 3);  // 3.7
  EXPECT_EQ(ratio_bin(255, 0), 7);    // 8 clamps to the last bin
  EXPECT_EQ(ratio_bin(0, 255), 0);
  EXPECT_EQ(intensity_bin(0, 0, 0), 0);
  EXPECT_EQ(intensity_bin(96, 96, 96), 3);
  EXPECT_EQ(intensity_bin(255, 255, 255), 7);
  EXPECT_EQ(intensity_bin(120, 140, 60), 3);  // 106
  EXPECT_EQ(texture_bin(0), 0);
  EXPECT_EQ(texture_bin(31), 0);
  EXPECT_EQ(texture_bin(32), 1);
  EXPECT_EQ(texture_bin(255), 7);
}

TEST(TerrainSamples, EachHistogramCountsEverySampleOnceUpToTheLimit) {
  TerrainSamples s;
  ASSERT_TRUE(s.add(70, 120, 45, 200, 30));  // R/G 2, R/B 4 (70/115), G/B 5 (120/165), I 2, T 6
  ASSERT_TRUE(s.add(120, 140, 60, 10, 50));  // R/G 3, R/B 5, G/B 5, I 3, T 0
  EXPECT_EQ(s.count, 2);
  EXPECT_EQ(s.contrast_sum, 80);
  EXPECT_EQ(s.bins[kRatioRedGreen * kTerrainBins + 2], 1);
  EXPECT_EQ(s.bins[kRatioRedGreen * kTerrainBins + 3], 1);
  EXPECT_EQ(s.bins[kRatioRedBlue * kTerrainBins + 4], 1);
  EXPECT_EQ(s.bins[kRatioRedBlue * kTerrainBins + 5], 1);
  EXPECT_EQ(s.bins[kRatioGreenBlue * kTerrainBins + 5], 2);
  EXPECT_EQ(s.bins[kIntensity * kTerrainBins + 2], 1);
  EXPECT_EQ(s.bins[kIntensity * kTerrainBins + 3], 1);
  EXPECT_EQ(s.bins[kTexture * kTerrainBins + 6], 1);
  EXPECT_EQ(s.bins[kTexture * kTerrainBins + 0], 1);
  for (int h = 0; h < kTerrainHistograms; ++h) {
    int total = 0;
    for (int i = 0; i < kTerrainBins; ++i)
      total += s.bins[static_cast<std::size_t>(h * kTerrainBins + i)];
    EXPECT_EQ(total, 2) << h;
  }

  TerrainSamples full;
  for (int i = 0; i < kTerrainMaxSamples; ++i)
    ASSERT_TRUE(full.add(255, 255, 255, 255, 255));
  EXPECT_TRUE(full.full());
  EXPECT_FALSE(full.add(0, 0, 0, 0, 0));
  EXPECT_EQ(full.count, kTerrainMaxSamples);
  EXPECT_EQ(full.contrast_sum, 255 * kTerrainMaxSamples);  // fits its 16 bits exactly
}

TEST(TerrainFeatures, NormalisedHistogramsAndContrast) {
  TerrainSamples s;
  s.add(70, 120, 45, 200, 51);
  s.add(70, 120, 45, 200, 51);
  s.add(120, 140, 60, 10, 0);
  s.add(120, 140, 60, 10, 0);
  const TerrainFeatures f = normalise(s);
  EXPECT_FLOAT_EQ(f.p[kRatioRedGreen * kTerrainBins + 2], 0.5f);
  EXPECT_FLOAT_EQ(f.p[kRatioRedGreen * kTerrainBins + 3], 0.5f);
  EXPECT_FLOAT_EQ(f.p[kRatioGreenBlue * kTerrainBins + 5], 1.0f);
  EXPECT_FLOAT_EQ(f.contrast, 102.0f / (255.0f * 4.0f));
  EXPECT_FLOAT_EQ(normalise(TerrainSamples{}).p[0], 0.0f);
}

TEST(TerrainFeatures, WeightedSumOfSquaredDifferences) {
  TerrainFeatures a, b;
  EXPECT_FLOAT_EQ(feature_distance(a, b, FeatureWeights{}), 0.0f);
  // R/G all in bin 2 against all in bin 3: 1 + 1 = 2, times the colour weight.
  a.p[kRatioRedGreen * kTerrainBins + 2] = 1.0f;
  b.p[kRatioRedGreen * kTerrainBins + 3] = 1.0f;
  // Texture half in bins 0 and 1 against all in bin 0: (0.5 - 1)^2 + 0.5^2 = 0.5.
  a.p[kTexture * kTerrainBins + 0] = 0.5f;
  a.p[kTexture * kTerrainBins + 1] = 0.5f;
  b.p[kTexture * kTerrainBins + 0] = 1.0f;
  a.contrast = 0.5f;  // 0.25
  const FeatureWeights w{2.0f, 1.0f, 4.0f, 8.0f};
  EXPECT_FLOAT_EQ(feature_distance(a, b, w), 2.0f * 2.0f + 4.0f * 0.5f + 8.0f * 0.25f);
  EXPECT_FLOAT_EQ(feature_distance(a, b, w), feature_distance(b, a, w));
}

TEST(TerrainFeatures, BlendIntoIsARunningMean) {
  TerrainFeatures m, c;
  m.p[0] = 1.0f;
  c.p[1] = 1.0f;
  c.contrast = 0.9f;
  blend_into(m, c, 1.0f);  // (m * 1 + c) / 2
  EXPECT_FLOAT_EQ(m.p[0], 0.5f);
  EXPECT_FLOAT_EQ(m.p[1], 0.5f);
  EXPECT_FLOAT_EQ(m.contrast, 0.45f);
  blend_into(m, c, 3.0f);  // (m * 3 + c) / 4
  EXPECT_FLOAT_EQ(m.p[0], 0.375f);
  EXPECT_FLOAT_EQ(m.p[1], 0.625f);
}

}  // namespace
}  // namespace traverse::perception
