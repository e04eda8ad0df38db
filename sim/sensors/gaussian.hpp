// Fixed-seed Gaussian noise for the simulated sensors (DESIGN.md section 8; section 3: lockstep
// runs repeat bit for bit). Box-Muller over std::mt19937 written out here, because the standard
// distributions may differ between library versions while mt19937's sequence may not.
#pragma once

#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>

namespace traverse::sim {

class Gaussian {
 public:
  explicit Gaussian(std::uint32_t seed = 1) : rng_(seed) {}

  // Uniform in (0, 1).
  double uniform() { return (static_cast<double>(rng_()) + 0.5) / 4294967296.0; }
  // Standard normal.
  double next() {
    const double u1 = uniform();
    const double u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
  }
  double next(double sigma) { return sigma * next(); }

 private:
  std::mt19937 rng_;
};

// First-order Gauss-Markov process: a bias that wanders with correlation time tau and a
// steady-state standard deviation sigma.
class GaussMarkov {
 public:
  void reset(double sigma, double tau_s, Gaussian& noise) {
    sigma_ = sigma;
    tau_s_ = tau_s;
    value_ = noise.next(sigma);
  }
  double step(double dt, Gaussian& noise) {
    const double a = std::exp(-dt / tau_s_);
    value_ = a * value_ + sigma_ * std::sqrt(1.0 - a * a) * noise.next();
    return value_;
  }
  double value() const { return value_; }

 private:
  double sigma_ = 0.0;
  double tau_s_ = 1.0;
  double value_ = 0.0;
};

}  // namespace traverse::sim
