// Seeded 2D value noise with fractal octaves, for the procedural terrain, material patches,
// vegetation height and (for the renderer) ground texture (DESIGN.md section 8). Lattice values
// come from an integer hash of (x, y, seed), so it needs no tables and never allocates, and the
// same seed gives the same world on every run.
#pragma once

#include <cstdint>

namespace traverse::sim {

class ValueNoise {
 public:
  explicit ValueNoise(std::uint32_t seed = 0) : seed_(seed) {}

  // In [-1, 1]; one lattice cell per unit, quintic interpolation (continuous slope).
  double at(double x, double y) const;
  // Sum of `octaves` layers, each at twice the frequency and half the amplitude, normalised back
  // to [-1, 1]. `scale` is the wavelength of the first layer.
  double fractal(double x, double y, double scale, int octaves) const;

  std::uint32_t seed() const { return seed_; }

 private:
  double lattice(std::int64_t ix, std::int64_t iy) const;
  std::uint32_t seed_;
};

}  // namespace traverse::sim
