#include "sim/world/value_noise.hpp"

#include <cmath>

namespace traverse::sim {
double ValueNoise::at(double x, double y) const {
  return at_inline(x, y);
}

double ValueNoise::fractal(double x, double y, double scale, int octaves) const {
  double sum = 0.0;
  double norm = 0.0;
  double amplitude = 1.0;
  double frequency = 1.0 / scale;
  for (int i = 0; i < octaves; ++i) {
    // Each octave is offset so the lattice points of different layers do not line up.
    const double offset = 17.31 * i;
    sum += amplitude * at(x * frequency + offset, y * frequency - offset);
    norm += amplitude;
    amplitude *= 0.5;
    frequency *= 2.0;
  }
  return norm > 0.0 ? sum / norm : 0.0;
}

}  // namespace traverse::sim
