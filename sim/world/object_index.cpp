#include "sim/world/object_index.hpp"

namespace traverse::sim {
namespace {

struct Box {
  double x0, y0, x1, y1;
};

}  // namespace

void ObjectIndex::build(const GridGeometry& area, std::span<const Tree> trees,
                        std::span<const Bush> bushes, std::span<const Rock> rocks,
                        std::span<const FenceSegment> fences) {
  x_min_ = area.x_min;
  y_min_ = area.y_min;
  bucket_ = kBucketSize;
  cols_ = static_cast<std::size_t>(std::ceil((area.x_max() - area.x_min) / bucket_)) + 1;
  rows_ = static_cast<std::size_t>(std::ceil((area.y_max() - area.y_min) / bucket_)) + 1;

  std::vector<std::pair<ObjectRef, Box>> items;
  for (std::size_t i = 0; i < trees.size(); ++i) {
    // The canopy is wider than the trunk; rays must find both.
    const double r = std::max(trees[i].trunk_radius, trees[i].canopy_radius);
    items.push_back({{ObjectKind::kTree, static_cast<std::uint32_t>(i)},
                     {trees[i].x - r, trees[i].y - r, trees[i].x + r, trees[i].y + r}});
  }
  for (std::size_t i = 0; i < bushes.size(); ++i) {
    const Bush& b = bushes[i];
    items.push_back({{ObjectKind::kBush, static_cast<std::uint32_t>(i)},
                     {b.x - b.radius, b.y - b.radius, b.x + b.radius, b.y + b.radius}});
  }
  for (std::size_t i = 0; i < rocks.size(); ++i) {
    const Rock& k = rocks[i];
    items.push_back({{ObjectKind::kRock, static_cast<std::uint32_t>(i)},
                     {k.x - k.radius, k.y - k.radius, k.x + k.radius, k.y + k.radius}});
  }
  for (std::size_t i = 0; i < fences.size(); ++i) {
    const FenceSegment& f = fences[i];
    const double h = f.thickness * 0.5;
    items.push_back({{ObjectKind::kFence, static_cast<std::uint32_t>(i)},
                     {std::min(f.x0, f.x1) - h, std::min(f.y0, f.y1) - h, std::max(f.x0, f.x1) + h,
                      std::max(f.y0, f.y1) + h}});
  }
  // Two passes: count per bucket, then fill (compressed rows, no per-bucket vectors).
  std::vector<std::uint32_t> counts(cols_ * rows_ + 1, 0);
  for (const auto& [ref, box] : items) {
    for (std::size_t r = row(box.y0); r <= row(box.y1); ++r) {
      for (std::size_t c = col(box.x0); c <= col(box.x1); ++c)
        ++counts[r * cols_ + c];
    }
  }
  offsets_.assign(cols_ * rows_ + 1, 0);
  for (std::size_t b = 0; b < cols_ * rows_; ++b)
    offsets_[b + 1] = offsets_[b] + counts[b];
  refs_.assign(offsets_.back(), ObjectRef{});
  std::vector<std::uint32_t> fill(offsets_.begin(), offsets_.end() - 1);
  for (const auto& [ref, box] : items) {
    for (std::size_t r = row(box.y0); r <= row(box.y1); ++r) {
      for (std::size_t c = col(box.x0); c <= col(box.x1); ++c)
        refs_[fill[r * cols_ + c]++] = ref;
    }
  }
}

}  // namespace traverse::sim
