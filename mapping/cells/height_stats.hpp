// Running height statistics of one map cell (paper section 4: "the average ground and obstacle
// elevation height; the variance, minimum and maximum height"; DESIGN.md section 6).
//
// Welford's method: one pass, no stored samples, numerically stable in float. The count saturates
// at 65535; from then on each sample weighs 1/65535 and m2 forgets one sample's worth per update,
// so the statistics keep following the terrain instead of overflowing.
#pragma once

#include <cstdint>
#include <limits>

namespace traverse::mapping::cells {

struct HeightStats {
  static constexpr std::uint16_t kMaxCount = std::numeric_limits<std::uint16_t>::max();

  float mean = 0.0f;
  float m2 = 0.0f;  // sum of squared differences from the mean
  float min = 0.0f;
  float max = 0.0f;
  std::uint16_t count = 0;

  void add(float z) {
    if (count == 0) {
      min = max = z;
    } else {
      min = z < min ? z : min;
      max = z > max ? z : max;
    }
    if (count < kMaxCount) {
      ++count;
    } else {
      m2 -= m2 / static_cast<float>(count);
    }
    const float n = static_cast<float>(count);
    const float delta = z - mean;
    mean += delta / n;
    m2 += delta * (z - mean);
  }
  // Population variance (divided by n); 0 with fewer than two samples.
  float variance() const { return count > 1 ? m2 / static_cast<float>(count) : 0.0f; }
};

}  // namespace traverse::mapping::cells
