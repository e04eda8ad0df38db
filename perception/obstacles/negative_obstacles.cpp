#include "perception/obstacles/negative_obstacles.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace traverse::perception {

namespace {

// Cell counts of a window, rounding so that 0.5 m / 0.1 m is 5 and not 4.
int cells_in(double length_m, double cell_m) {
  return static_cast<int>(std::floor(length_m / cell_m + 1e-9));
}

}  // namespace

const char* check_negative_obstacle_params(const NegativeObstacleParams& p) {
  if (!(p.cell_size_m >= 0.01 && p.cell_size_m <= 1.0))
    return "cell_size_m must be in 0.01..1";
  if (!(p.max_x_m > p.min_x_m))
    return "max_x_m must be above min_x_m";
  if (!(p.half_width_m > 0.0))
    return "half_width_m must be positive";
  const double nx = (p.max_x_m - p.min_x_m) / p.cell_size_m;
  const double ny = 2.0 * p.half_width_m / p.cell_size_m;
  if (nx > 4000.0 || ny > 4000.0 || nx * ny > 1'000'000.0)
    return "the window has too many cells (at most 4000 a side and 1000000 in all)";
  if (!(p.depth_m > 0.0))
    return "depth_m must be positive";
  if (!(p.max_gap_m >= 0.0) || !(p.min_hole_m >= 0.0) || !(p.fill_m >= 0.0))
    return "max_gap_m, min_hole_m and fill_m must not be negative";
  if (p.min_points < 1)
    return "min_points must be at least 1";
  return nullptr;
}

NegativeObstacleDetector::NegativeObstacleDetector(const NegativeObstacleParams& params)
    : params_(params),
      nx_(std::max(cells_in(params.max_x_m - params.min_x_m, params.cell_size_m), 1)),
      ny_(std::max(cells_in(2.0 * params.half_width_m, params.cell_size_m), 1)),
      max_gap_cells_(cells_in(params.max_gap_m, params.cell_size_m)),
      min_hole_cells_(cells_in(params.min_hole_m, params.cell_size_m)),
      fill_cells_(cells_in(params.fill_m, params.cell_size_m)),
      capacity_(static_cast<int>(static_cast<std::size_t>(nx_) * ny_)),
      count_(std::make_unique<std::uint16_t[]>(static_cast<std::size_t>(nx_) * ny_)),
      mean_z_(std::make_unique<float[]>(static_cast<std::size_t>(nx_) * ny_)),
      obstacle_top_(std::make_unique<float[]>(static_cast<std::size_t>(nx_) * ny_)),
      // A cell is a border once (is_border_), so one slot per cell always suffices.
      is_border_(std::make_unique<std::uint8_t[]>(static_cast<std::size_t>(nx_) * ny_)),
      borders_(std::make_unique<NegativeBorderCell[]>(static_cast<std::size_t>(nx_) * ny_)) {}

float NegativeObstacleDetector::mean_height(int ix, int iy) const {
  const std::size_t i = index(ix, iy);
  return mean_z_[i];
}

int NegativeObstacleDetector::detect(std::span<const VehiclePoint> points,
                                     std::span<const PointLabel> labels) {
  const std::size_t cells = static_cast<std::size_t>(nx_) * ny_;
  std::fill_n(count_.get(), cells, std::uint16_t{0});
  std::fill_n(mean_z_.get(), cells, 0.0f);
  std::fill_n(obstacle_top_.get(), cells, -std::numeric_limits<float>::infinity());
  border_count_ = 0;

  const std::size_t n = std::min(points.size(), labels.size());
  for (std::size_t i = 0; i < n; ++i) {
    const bool obstacle = labels[i] == PointLabel::kObstacle;
    if (labels[i] != PointLabel::kGround && !obstacle)
      continue;
    const VehiclePoint& p = points[i];
    const double fx = (p.x - params_.min_x_m) / params_.cell_size_m;
    const double fy = (p.y + params_.half_width_m) / params_.cell_size_m;
    if (!(fx >= 0.0 && fx < nx_ && fy >= 0.0 && fy < ny_))
      continue;
    const std::size_t c = index(static_cast<int>(fx), static_cast<int>(fy));
    if (obstacle) {
      obstacle_top_[c] = std::max(obstacle_top_[c], p.z);
      continue;
    }
    if (count_[c] == std::numeric_limits<std::uint16_t>::max())
      continue;
    ++count_[c];
    mean_z_[c] += p.z;  // the sum for now
  }
  // Once per frame, not once per scan that reads the cell.
  for (std::size_t c = 0; c < cells; ++c)
    if (count_[c] > 0)
      mean_z_[c] /= static_cast<float>(count_[c]);
  std::fill_n(is_border_.get(), cells, std::uint8_t{0});
  for (int iy = 0; iy < ny_; ++iy)
    scan_line({.ix0 = 0, .iy0 = iy, .dix = 1, .diy = 0, .length = nx_});
  if (params_.lateral) {
    // Each row outward from the centre line, to the left and to the right.
    const int centre = ny_ / 2;
    for (int ix = 0; ix < nx_; ++ix) {
      scan_line({.ix0 = ix, .iy0 = centre, .dix = 0, .diy = 1, .length = ny_ - centre});
      scan_line({.ix0 = ix, .iy0 = centre - 1, .dix = 0, .diy = -1, .length = centre});
    }
  }
  return border_count_;
}

void NegativeObstacleDetector::scan_line(const Line& line) {
  int edge = -1;  // the last position at ground level
  float edge_z = 0.0f;
  bool edge_marked = false;
  float lowest = 0.0f;
  int last_low = -1;  // the furthest position seen below the marked edge
  // The edge's border, for its depth (null if full, or if the other scan found it first).
  NegativeBorderCell* marked = nullptr;
  float gap_top = -std::numeric_limits<float>::infinity();  // highest obstacle since the edge
  for (int k = 0; k < line.length; ++k) {
    const std::size_t c = index(line.ix(k), line.iy(k));
    if (count_[c] < params_.min_points) {
      gap_top = std::max(gap_top, obstacle_top_[c]);
      continue;
    }
    const float z = mean_z_[c];
    if (edge < 0) {
      edge = k;
      edge_z = z;
      gap_top = obstacle_top_[c];
      continue;
    }
    const int gap = k - edge - 1;
    const bool low = z < edge_z - static_cast<float>(params_.depth_m);
    // Ground hidden behind something standing above the edge (a bush, a rock) is its shadow, not
    // a hole; and low ground beyond it is stereo's mismatch on its texture, seen through it.
    const bool shadowed = params_.shadow_height_m > 0.0 &&
                          gap_top > edge_z + static_cast<float>(params_.shadow_height_m);
    gap_top = std::max(gap_top, obstacle_top_[c]);
    if (low) {
      // Close behind the edge, or beyond a gap long enough to be a hole on its own.
      if (!edge_marked && !shadowed &&
          (gap <= max_gap_cells_ || (min_hole_cells_ > 0 && gap >= min_hole_cells_))) {
        edge_marked = true;
        lowest = z;
        last_low = k;
        marked = add_border(line.ix(edge), line.iy(edge), edge_z - z, BorderKind::kDrop);
      } else if (edge_marked) {
        // The bottom as one stretch: a low cell further than a gap from the last one is a
        // mismatch (leaves, shadows), not more of the hole.
        if (k - last_low - 1 <= max_gap_cells_)
          last_low = k;
        // Report the deepest point seen beyond the edge.
        if (z < lowest) {
          lowest = z;
          if (marked != nullptr)
            marked->depth_m = edge_z - z;
        }
      }
      continue;
    }
    if (!edge_marked && min_hole_cells_ > 0 && gap >= min_hole_cells_ && !shadowed) {
      add_border(line.ix(edge), line.iy(edge), 0.0f, BorderKind::kHole);
      fill_behind(line, edge, -1, k, 0.0f, BorderKind::kHole);
    } else if (edge_marked) {
      fill_behind(line, edge, last_low, k, edge_z - lowest, BorderKind::kDrop);
    }
    edge = k;
    edge_z = z;
    edge_marked = false;
    gap_top = obstacle_top_[c];
  }
  if (edge_marked)
    fill_behind(line, edge, last_low, line.length, edge_z - lowest, BorderKind::kDrop);
}

void NegativeObstacleDetector::fill_behind(const Line& line, int edge, int last_low,
                                           int next_ground, float depth, BorderKind kind) {
  const int reach = params_.fill_low ? std::max(edge + fill_cells_, last_low) : edge + fill_cells_;
  const int last = std::min(reach, next_ground - 1);
  for (int k = edge + 1; k <= last; ++k)
    add_border(line.ix(k), line.iy(k), depth, kind);
}

NegativeBorderCell* NegativeObstacleDetector::add_border(int ix, int iy, float depth,
                                                         BorderKind kind) {
  std::uint8_t& taken = is_border_[index(ix, iy)];
  if (taken != 0 || border_count_ >= capacity_)
    return nullptr;  // found by the other scan already (or full: it never is)
  taken = 1;
  NegativeBorderCell& b = borders_[border_count_++];
  b.x_m = static_cast<float>(params_.min_x_m + (ix + 0.5) * params_.cell_size_m);
  b.y_m = static_cast<float>(-params_.half_width_m + (iy + 0.5) * params_.cell_size_m);
  b.height_m = mean_height(ix, iy);
  b.depth_m = depth;
  b.ix = static_cast<std::int16_t>(ix);
  b.iy = static_cast<std::int16_t>(iy);
  b.kind = kind;
  return &b;
}

}  // namespace traverse::perception
