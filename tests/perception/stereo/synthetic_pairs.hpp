// Synthetic rectified pairs with known disparities for the matcher tests (paper section 3.1.1):
// random texture shifted by a constant, a smooth texture whose disparity grows down the image as
// on flat ground, and a textured box in front of a textured wall with its occluded band marked.
// Random bytes come from mt19937's raw output, which the standard fixes on every platform, so the
// pairs are the same on every board.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "perception/stereo/disparity_matcher.hpp"

namespace traverse::perception::test_pairs {

constexpr float kOccluded = -1.0F;

struct Pair {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> left, right;
  std::vector<float> truth;  // left-image disparity in pixels, kOccluded where the right misses it

  Pair(int w, int h)
      : width(w),
        height(h),
        left(static_cast<std::size_t>(w) * h),
        right(left.size()),
        truth(left.size()) {}
  std::size_t at(int x, int y) const { return static_cast<std::size_t>(y) * width + x; }
  GreyView left_view() const { return {left.data(), width, height, width}; }
  GreyView right_view() const { return {right.data(), width, height, width}; }
};

struct Disparity {
  Disparity(int w, int h) : width(w), height(h), data(static_cast<std::size_t>(w) * h, 0) {}
  DisparityView view() { return {data.data(), width, height, width}; }
  std::int16_t at(int x, int y) const { return data[static_cast<std::size_t>(y) * width + x]; }
  int width, height;
  std::vector<std::int16_t> data;
};

struct Noise {
  Noise(int w, int h, std::uint32_t seed) : width(w), bytes(static_cast<std::size_t>(w) * h) {
    std::mt19937 rng(seed);
    for (auto& v : bytes)
      v = static_cast<std::uint8_t>(rng() >> 24);
  }
  std::uint8_t operator()(int x, int y) const {
    return bytes[static_cast<std::size_t>(y) * width + x];
  }
  int width;
  std::vector<std::uint8_t> bytes;
};

// Smooth random texture defined at every real x: lattice noise blurred by a Gaussian
// (sigma 0.7 px), so a copy shifted by a fraction of a pixel needs no interpolation.
class SmoothNoise {
 public:
  SmoothNoise(int w, int h, std::uint32_t seed) : width_(w + 2 * kPad), rows_(h) {
    const Noise n(width_, h + 2 * kPad, seed);
    blurred_.resize(static_cast<std::size_t>(width_) * h);
    for (int y = 0; y < h; ++y) {
      for (int i = 0; i < width_; ++i) {
        double s = 0.0;
        for (int k = -kPad; k <= kPad; ++k)
          s += (n(i, y + kPad + k) - 127.5) * gauss(k);
        blurred_[static_cast<std::size_t>(y) * width_ + i] = s;
      }
    }
  }
  std::uint8_t operator()(double x, int y) const {
    const int i0 = static_cast<int>(std::floor(x));
    double s = 0.0;
    for (int i = i0 - kPad; i <= i0 + kPad + 1; ++i)
      s += blurred_[static_cast<std::size_t>(y) * width_ + (i + kPad)] * gauss(x - i);
    return static_cast<std::uint8_t>(std::lround(std::clamp(128.0 + 0.1 * s, 0.0, 255.0)));
  }

 private:
  static constexpr int kPad = 4;
  static double gauss(double t) { return std::exp(-t * t / (2 * 0.7 * 0.7)); }
  int width_;
  int rows_;
  std::vector<double> blurred_;
};

// Left pixel x with disparity d is right pixel x - d, so right(x) = left(x + d).
inline Pair constant_pair(int w, int h, int d) {
  Pair p(w, h);
  const Noise world(w + d, h, 7);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      p.left[p.at(x, y)] = world(x, y);
      p.right[p.at(x, y)] = world(x + d, y);
      p.truth[p.at(x, y)] = static_cast<float>(d);
    }
  }
  return p;
}

// Disparity growing linearly down the image, as on flat ground ahead of the vehicle.
inline Pair slanted_pair(int w, int h, double d_top, double d_bottom) {
  Pair p(w, h);
  const SmoothNoise texture(w + static_cast<int>(std::ceil(std::max(d_top, d_bottom))) + 2, h, 11);
  for (int y = 0; y < h; ++y) {
    const double d = d_top + (d_bottom - d_top) * y / (h - 1);
    for (int x = 0; x < w; ++x) {
      p.left[p.at(x, y)] = texture(x, y);
      p.right[p.at(x, y)] = texture(x + d, y);
      p.truth[p.at(x, y)] = static_cast<float>(d);
    }
  }
  return p;
}

// A textured box at disparity `fore` in front of a textured wall at `back`. Between the box's
// left edge and fore - back pixels left of it, the left camera sees wall the right one cannot.
struct BoxScene {
  int x0, x1, y0, y1;
  int back, fore;
};
inline Pair box_pair(int w, int h, const BoxScene& s) {
  Pair p(w, h);
  const Noise wall(w + s.fore, h, 21);
  const Noise box(w + s.fore, h, 22);
  auto in_box = [&](int x, int y) { return x >= s.x0 && x < s.x1 && y >= s.y0 && y < s.y1; };
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      p.left[p.at(x, y)] = in_box(x, y) ? box(x, y) : wall(x, y);
      p.right[p.at(x, y)] = in_box(x + s.fore, y) ? box(x + s.fore, y) : wall(x + s.back, y);
      float t = static_cast<float>(in_box(x, y) ? s.fore : s.back);
      if (!in_box(x, y) && in_box(x - s.back + s.fore, y))
        t = kOccluded;
      p.truth[p.at(x, y)] = t;
    }
  }
  return p;
}

}  // namespace traverse::perception::test_pairs
