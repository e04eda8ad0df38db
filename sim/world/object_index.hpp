// A uniform bucket grid over the world's objects (DESIGN.md section 8), so that the vehicle's
// contact checks, the infrared rays and the renderer's per-pixel rays test only the objects near
// them instead of every tree and bush of the course. Built once at start-up; queries never
// allocate. Each object is listed in every bucket its footprint's bounding box overlaps.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include "sim/world/grid.hpp"
#include "sim/world/objects.hpp"

namespace traverse::sim {

struct ObjectRef {
  ObjectKind kind = ObjectKind::kNone;
  std::uint32_t index = 0;
};

class ObjectIndex {
 public:
  static constexpr double kBucketSize = 2.0;

  void build(const GridGeometry& area, std::span<const Tree> trees, std::span<const Bush> bushes,
             std::span<const Rock> rocks, std::span<const FenceSegment> fences);

  // Calls fn(ref) for every object whose footprint box may overlap [x0, x1] x [y0, y1] (an
  // object can be reported more than once).
  template <class Fn>
  void for_box(double x0, double y0, double x1, double y1, Fn&& fn) const {
    if (cols_ == 0)
      return;
    const std::size_t c0 = col(x0), c1 = col(x1), r0 = row(y0), r1 = row(y1);
    for (std::size_t r = r0; r <= r1; ++r) {
      for (std::size_t c = c0; c <= c1; ++c)
        visit_bucket(r * cols_ + c, fn);
    }
  }

  // Walks the buckets that the ray o + t d (xy part; d need not be unit) crosses, nearest first,
  // calling fn(ref) for their objects. `best` is the caller's nearest hit so far: the walk stops
  // once the current bucket ends beyond it, or beyond max_t.
  template <class Fn>
  void for_ray(double ox, double oy, double dx, double dy, double max_t, const double& best,
               Fn&& fn) const {
    if (cols_ == 0)
      return;
    if (!inside(ox, oy)) {
      // Rare (rays from outside the world): every object.
      for (std::size_t b = 0; b + 1 < offsets_.size(); ++b)
        visit_bucket(b, fn);
      return;
    }
    constexpr double kInf = std::numeric_limits<double>::infinity();
    auto c = static_cast<std::int64_t>(col(ox));
    auto r = static_cast<std::int64_t>(row(oy));
    const int step_c = dx > 0.0 ? 1 : -1;
    const int step_r = dy > 0.0 ? 1 : -1;
    double t_c =
        dx != 0.0 ? (x_min_ + bucket_ * static_cast<double>(c + (dx > 0.0)) - ox) / dx : kInf;
    double t_r =
        dy != 0.0 ? (y_min_ + bucket_ * static_cast<double>(r + (dy > 0.0)) - oy) / dy : kInf;
    const double dt_c = dx != 0.0 ? bucket_ / std::abs(dx) : kInf;
    const double dt_r = dy != 0.0 ? bucket_ / std::abs(dy) : kInf;
    while (true) {
      visit_bucket(static_cast<std::size_t>(r) * cols_ + static_cast<std::size_t>(c), fn);
      const double t_exit = std::min(t_c, t_r);
      if (best <= t_exit || t_exit > max_t)
        return;
      if (t_c < t_r) {
        c += step_c;
        t_c += dt_c;
      } else {
        r += step_r;
        t_r += dt_r;
      }
      if (c < 0 || r < 0 || c >= static_cast<std::int64_t>(cols_) ||
          r >= static_cast<std::int64_t>(rows_)) {
        // Leaving the area: objects beyond it are filed in the border buckets.
        visit_border(fn);
        return;
      }
    }
  }

 private:
  std::size_t col(double x) const {
    const double f = std::floor((x - x_min_) / bucket_);
    return static_cast<std::size_t>(std::clamp(f, 0.0, static_cast<double>(cols_ - 1)));
  }
  std::size_t row(double y) const {
    const double f = std::floor((y - y_min_) / bucket_);
    return static_cast<std::size_t>(std::clamp(f, 0.0, static_cast<double>(rows_ - 1)));
  }
  bool inside(double x, double y) const {
    return x >= x_min_ && y >= y_min_ && x < x_min_ + bucket_ * static_cast<double>(cols_) &&
           y < y_min_ + bucket_ * static_cast<double>(rows_);
  }
  template <class Fn>
  void visit_border(Fn& fn) const {
    for (std::size_t c = 0; c < cols_; ++c) {
      visit_bucket(c, fn);
      if (rows_ > 1)
        visit_bucket((rows_ - 1) * cols_ + c, fn);
    }
    for (std::size_t r = 1; r + 1 < rows_; ++r) {
      visit_bucket(r * cols_, fn);
      if (cols_ > 1)
        visit_bucket(r * cols_ + cols_ - 1, fn);
    }
  }
  template <class Fn>
  void visit_bucket(std::size_t b, Fn& fn) const {
    for (std::uint32_t i = offsets_[b]; i < offsets_[b + 1]; ++i)
      fn(refs_[i]);
  }

  double x_min_ = 0.0;
  double y_min_ = 0.0;
  double bucket_ = kBucketSize;
  std::size_t cols_ = 0;
  std::size_t rows_ = 0;
  std::vector<std::uint32_t> offsets_;  // bucket b's refs are refs_[offsets_[b] .. offsets_[b+1])
  std::vector<ObjectRef> refs_;
};

}  // namespace traverse::sim
