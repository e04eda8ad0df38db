#include "sim/world/value_noise.hpp"

#include <cmath>

namespace traverse::sim {
namespace {

std::uint32_t hash3(std::uint32_t a, std::uint32_t b, std::uint32_t c) {
  // A 32-bit avalanche mix (lowbias32 by Chris Wellons) over the three words.
  std::uint32_t h = a * 0x9E3779B1u ^ (b + 0x7F4A7C15u) * 0x85EBCA77u ^ (c + 0x165667B1u);
  h ^= h >> 16;
  h *= 0x7FEB352Du;
  h ^= h >> 15;
  h *= 0x846CA68Bu;
  h ^= h >> 16;
  return h;
}

double fade(double t) {
  return t * t * t * (t * (t * 6.0 - 15.0) + 10.0);
}

}  // namespace

double ValueNoise::lattice(std::int64_t ix, std::int64_t iy) const {
  const std::uint32_t h =
      hash3(static_cast<std::uint32_t>(ix), static_cast<std::uint32_t>(iy), seed_);
  return static_cast<double>(h) / 2147483647.5 - 1.0;
}

double ValueNoise::at(double x, double y) const {
  const double fx = std::floor(x);
  const double fy = std::floor(y);
  const auto ix = static_cast<std::int64_t>(fx);
  const auto iy = static_cast<std::int64_t>(fy);
  const double u = fade(x - fx);
  const double v = fade(y - fy);
  const double a = lattice(ix, iy);
  const double b = lattice(ix + 1, iy);
  const double c = lattice(ix, iy + 1);
  const double d = lattice(ix + 1, iy + 1);
  return (a + (b - a) * u) + ((c + (d - c) * u) - (a + (b - a) * u)) * v;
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
