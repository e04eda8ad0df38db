#include "perception/colour_model/colour_histogram.hpp"

#include <algorithm>
#include <cmath>

namespace traverse::perception {

void ColourHistogram::clear() {
  bins_.fill(0.0F);
}

float ColourHistogram::total() const {
  double sum = 0.0;
  for (float b : bins_)
    sum += b;
  return static_cast<float>(sum);
}

bool ColourHistogram::normalise() {
  const float sum = total();
  if (!(sum > 0.0F))
    return false;
  for (float& b : bins_)
    b /= sum;
  return true;
}

double bhattacharyya_coefficient(const ColourHistogram& a, const ColourHistogram& b) {
  double sum = 0.0;
  for (int i = 0; i < kColourBinCount; ++i)
    sum += std::sqrt(static_cast<double>(a[i]) * static_cast<double>(b[i]));
  return sum;
}

double histogram_distance(const ColourHistogram& a, const ColourHistogram& b) {
  // Rounding can push the coefficient of equal histograms a hair above 1.
  const double bc = std::min(1.0, bhattacharyya_coefficient(a, b));
  return std::sqrt(1.0 - bc);
}

void fuse_histogram(ColourHistogram& model, float& weight, const ColourHistogram& h, float c,
                    float w_max) {
  const float denominator = weight + c;
  for (int i = 0; i < kColourBinCount; ++i)
    model[i] = (weight * model[i] + c * h[i]) / denominator;
  weight = std::min(weight + c, w_max);
}

}  // namespace traverse::perception
