// Synthetic scenes for the colour classifier tests (paper section 3.1.2): a camera whose horizon
// is at row 139.5 and whose ground trapezoid lies in the lower middle of a 640 x 480 image, and
// images painted region by region with deterministic noise.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include "perception/colour_model/colour_model_config.hpp"
#include "perception/colour_model/image_reduce.hpp"
#include "perception/colour_model/model_set.hpp"

namespace traverse::perception::test_scene {

using Bgr = std::array<std::uint8_t, 3>;

constexpr Bgr kGrass{40, 140, 60};  // B, G, R
constexpr Bgr kDirt{40, 70, 120};
constexpr Bgr kSky{210, 190, 170};
constexpr Bgr kMulch{40, 60, 90};
constexpr Bgr kOrange{30, 110, 240};
constexpr Bgr kLime{225, 230, 230};
constexpr double kHorizon = 139.5;

inline ColourModelConfig scene_config() {
  ColourModelConfig c;
  c.camera.width = 640;
  c.camera.height = 480;
  c.camera.focal_px = 400.0;
  c.camera.cx = 319.5;
  c.camera.cy = 239.5;
  c.camera.z_m = 1.0;
  c.camera.pitch_rad = std::atan(0.25);  // horizon 100 rows above the centre
  c.area = GroundArea{1.5, 2.0, 1.0};
  c.max_ground_models = 4;
  c.match_distance = 0.3;
  c.learning_frames = 3;
  c.background_samples = 500;
  return c;
}

struct Image {
  int width = 640;
  int height = 480;
  std::vector<std::uint8_t> data = std::vector<std::uint8_t>(640 * 480 * 3);
  BgrView view() const { return BgrView{data.data(), width, height, 3 * width}; }
  void set(int u, int v, Bgr c) {
    std::uint8_t* p = &data[(static_cast<std::size_t>(v) * width + u) * 3];
    p[0] = c[0];
    p[1] = c[1];
    p[2] = c[2];
  }
};

// `colour_at(u, v)` for every pixel, with uniform noise in [-noise, noise] per channel.
template <class Fn>
Image paint(Fn&& colour_at, int noise, std::uint64_t seed) {
  Image image;
  ColourRandom random(seed);
  for (int v = 0; v < image.height; ++v) {
    for (int u = 0; u < image.width; ++u) {
      Bgr c = colour_at(u, v);
      if (noise > 0) {
        for (auto& ch : c) {
          const int n =
              static_cast<int>(random.below(static_cast<std::uint32_t>(2 * noise + 1))) - noise;
          ch = static_cast<std::uint8_t>(std::clamp(ch + n, 0, 255));
        }
      }
      image.set(u, v, c);
    }
  }
  return image;
}

// Sky above the horizon; below it, ground that is `ground_b` on a fraction `tenths / 10` of the
// pixels (a fixed dither) and `ground_a` elsewhere.
inline Image ground_scene(Bgr ground_a, Bgr ground_b, int tenths) {
  return paint(
      [&](int u, int v) {
        if (v < kHorizon)
          return kSky;
        return (u * 7 + v * 13) % 10 < tenths ? ground_b : ground_a;
      },
      0, 1);
}

}  // namespace traverse::perception::test_scene
