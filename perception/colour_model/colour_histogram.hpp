// The colour model of SP1's colour classifier (paper section 3.1.2: "a 30 x 30 histogram of red (R)
// and green (G) gives the best results"; DESIGN.md section 3: static sizes). Bins index the raw
// 8-bit R and G values, as the paper says (not chromaticity); docs/color-model.md says why. Models
// are kept normalised (bins sum to 1) so that ground and background counts compare directly.
#pragma once

#include <array>
#include <cstdint>

namespace traverse::perception {

constexpr int kColourBins = 30;  // per axis
constexpr int kColourBinCount = kColourBins * kColourBins;

// Bin of an 8-bit (R, G) pair: r * 30 / 256 on each axis, R major.
constexpr int colour_bin(std::uint8_t r, std::uint8_t g) {
  return (r * kColourBins / 256) * kColourBins + (g * kColourBins / 256);
}

// A 30x30 R-G histogram. Counting (add) and the normalised form share one type so that a frame's
// histogram and a fused model are interchangeable.
class ColourHistogram {
 public:
  void clear();
  void add(std::uint8_t r, std::uint8_t g) { bins_[colour_bin(r, g)] += 1.0F; }
  void add_bin(int bin, float amount) { bins_[bin] += amount; }

  float total() const;
  // Divides by the total; false (and unchanged) when the histogram is empty.
  bool normalise();

  float operator[](int bin) const { return bins_[bin]; }
  float& operator[](int bin) { return bins_[bin]; }
  const std::array<float, kColourBinCount>& bins() const { return bins_; }

 private:
  std::array<float, kColourBinCount> bins_{};
};

// Bhattacharyya coefficient sum(sqrt(p q)) of two normalised histograms: 1 for equal, 0 for
// disjoint.
double bhattacharyya_coefficient(const ColourHistogram& a, const ColourHistogram& b);
// The Hellinger form sqrt(1 - coefficient): 0 for equal, 1 for disjoint. The learning threshold
// is in these terms (config/color_model.toml, match_distance).
double histogram_distance(const ColourHistogram& a, const ColourHistogram& b);

// Temporal fusion of a model with a new normalised histogram, the paper's running average applied
// to bins: model = (w model + c h) / (w + c), then w = min(w + c, w_max). With w = 0 the model
// becomes h.
void fuse_histogram(ColourHistogram& model, float& weight, const ColourHistogram& h, float c,
                    float w_max);

}  // namespace traverse::perception
