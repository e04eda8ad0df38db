// Seeded 2D value noise with fractal octaves, for the procedural terrain, material patches,
// vegetation height and (for the renderer) ground texture (DESIGN.md section 8). Lattice values
// come from an integer hash of (x, y, seed), so it needs no tables and never allocates, and the
// same seed gives the same world on every run.
#pragma once

#include <cmath>
#include <cstdint>

namespace traverse::sim {
namespace value_noise_detail {

inline std::uint32_t hash3(std::uint32_t a, std::uint32_t b, std::uint32_t c) {
  // A 32-bit avalanche mix (lowbias32 by Chris Wellons) over the three words.
  std::uint32_t h = a * 0x9E3779B1u ^ (b + 0x7F4A7C15u) * 0x85EBCA77u ^ (c + 0x165667B1u);
  h ^= h >> 16;
  h *= 0x7FEB352Du;
  h ^= h >> 15;
  h *= 0x846CA68Bu;
  h ^= h >> 16;
  return h;
}

inline double fade(double t) {
  return t * t * t * (t * (t * 6.0 - 15.0) + 10.0);
}

}  // namespace value_noise_detail

class ValueNoise {
 public:
  explicit ValueNoise(std::uint32_t seed = 0) : seed_(seed) {}

  // In [-1, 1]; one lattice cell per unit, quintic interpolation (continuous slope).
  double at(double x, double y) const;
  // The same value, inline, for per-pixel callers (the renderer's texture): bit for bit at().
  double at_inline(double x, double y) const {
    using value_noise_detail::fade;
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
  // at() again, keeping the last lattice cell's four corner values in `cache`: callers that
  // sample nearby points in turn (a renderer's neighbouring pixels) skip most of the hashing.
  // Bit for bit at().
  struct CellCache {
    std::int64_t ix = INT64_MIN;
    std::int64_t iy = INT64_MIN;
    double a = 0.0, b = 0.0, c = 0.0, d = 0.0;
  };
  double at_cached(double x, double y, CellCache& cache) const {
    using value_noise_detail::fade;
    const double fx = std::floor(x);
    const double fy = std::floor(y);
    const auto ix = static_cast<std::int64_t>(fx);
    const auto iy = static_cast<std::int64_t>(fy);
    const double u = fade(x - fx);
    const double v = fade(y - fy);
    if (ix != cache.ix || iy != cache.iy) {
      cache = {ix,
               iy,
               lattice(ix, iy),
               lattice(ix + 1, iy),
               lattice(ix, iy + 1),
               lattice(ix + 1, iy + 1)};
    }
    const double a = cache.a, b = cache.b, c = cache.c, d = cache.d;
    return (a + (b - a) * u) + ((c + (d - c) * u) - (a + (b - a) * u)) * v;
  }
  // Sum of `octaves` layers, each at twice the frequency and half the amplitude, normalised back
  // to [-1, 1]. `scale` is the wavelength of the first layer.
  double fractal(double x, double y, double scale, int octaves) const;

  std::uint32_t seed() const { return seed_; }

 private:
  double lattice(std::int64_t ix, std::int64_t iy) const {
    const std::uint32_t h = value_noise_detail::hash3(static_cast<std::uint32_t>(ix),
                                                      static_cast<std::uint32_t>(iy), seed_);
    return static_cast<double>(h) / 2147483647.5 - 1.0;
  }
  std::uint32_t seed_;
};

}  // namespace traverse::sim
