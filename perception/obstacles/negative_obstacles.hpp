// SP1 negative obstacles (ditches, holes) from a high-resolution ground map around the vehicle
// (paper section 3.1.1: "maintains its own high-resolution ground map ... identifies the pixels
// ... below the ground level and large enough ... detects only the borders"; DESIGN.md section 1).
// Each frame, the ground points go into a fine grid over a fixed window ahead of the vehicle; each
// lateral strip of the grid is then scanned outward (and, with `lateral`, each row sideways), and
// the last ground cell before the ground falls away (or goes missing over a hole's length) is a
// border cell, unless an obstacle standing between them hides that ground (its shadow). Sized at
// construction; detect() allocates nothing and never throws.
#pragma once

#include <cstdint>
#include <memory>
#include <span>

#include "perception/obstacles/obstacle_labeler.hpp"
#include "perception/stereo/reprojection.hpp"

namespace traverse::perception {

struct NegativeObstacleParams {
  double cell_size_m = 0.1;
  // The window, in the vehicle frame: x in [min_x_m, max_x_m), y in [-half_width_m, half_width_m).
  double min_x_m = 0.5;
  double max_x_m = 6.0;
  double half_width_m = 3.0;
  // A cell this much below the last ground cell before it is below the ground level.
  double depth_m = 0.15;
  // Cells without points allowed between the edge and the first cell below ground (a longer gap
  // counts when it is at least min_hole_m).
  double max_gap_m = 0.5;
  // Ground seen, then missing for at least this long, then seen again at the same level: the
  // hole's bottom was hidden by its near edge. 0 turns the rule off.
  double min_hole_m = 0.5;
  // An obstacle point this much above the edge, between it and the low or hidden ground, casts a
  // shadow (a bush, a rock): the ground there is hidden by it, and low points seen past it are
  // stereo's mismatches on its texture. No border then. 0 turns the check off.
  double shadow_height_m = 0.0;
  // Behind a border, the cells up to this far (and before the next ground seen at the edge's
  // level) are borders too: the hole itself, so the planner's map holds a band the vehicle's
  // width keeps clear of and not a line it drives along. 0: the edge cell alone.
  double fill_m = 0.0;
  // Behind a drop's edge, every cell up to the last one seen below it (and before the next ground
  // at the edge's level) is a border too: the hole's bottom as far as it was seen, and the part
  // its edge hides. Unlike fill_m it marks only where low ground was measured, so a hole that
  // is only missing ground (stereo's gaps on grass) stays a line.
  bool fill_low = false;
  // Also scan each row sideways, outward from the vehicle's centre line to the left and to the
  // right: a ditch alongside the vehicle has its edge across those rows, while every strip along
  // x stays on one side of it (all ground, or all bottom) and finds nothing.
  bool lateral = false;
  int min_points = 1;  // points a cell needs to count as seen
};

// Null when the parameters are usable, else what is wrong.
const char* check_negative_obstacle_params(const NegativeObstacleParams& params);

enum class BorderKind : std::uint8_t {
  kDrop = 0,  // ground beyond the edge is lower by more than depth_m
  kHole = 1,  // ground beyond the edge is missing for at least min_hole_m
};

// The near edge of a negative obstacle: the centre of the last ground cell before it (or, with
// fill_m, of a cell of the hole behind it).
struct NegativeBorderCell {
  float x_m = 0.0f;  // vehicle frame
  float y_m = 0.0f;
  float height_m = 0.0f;  // mean ground height of the edge cell
  float depth_m = 0.0f;   // edge height - lowest cell seen beyond it (0 for kHole)
  std::int16_t ix = 0;    // cell along x (outward), from min_x_m
  std::int16_t iy = 0;    // cell along y, from -half_width_m
  BorderKind kind = BorderKind::kDrop;
  std::uint8_t reserved[3] = {};
};

class NegativeObstacleDetector {
 public:
  // `params` must pass check_negative_obstacle_params.
  explicit NegativeObstacleDetector(const NegativeObstacleParams& params);

  // Builds this frame's ground map from the kGround points (labels[i] belongs to points[i]) and
  // finds the borders. Returns the number of border cells. Allocation-free.
  int detect(std::span<const VehiclePoint> points, std::span<const PointLabel> labels);

  std::span<const NegativeBorderCell> borders() const {
    return {borders_.get(), static_cast<std::size_t>(border_count_)};
  }
  int cells_x() const { return nx_; }
  int cells_y() const { return ny_; }
  // This frame's ground map: points in a cell and their mean height (0 when empty).
  int points_in(int ix, int iy) const { return count_[index(ix, iy)]; }
  float mean_height(int ix, int iy) const;
  const NegativeObstacleParams& params() const { return params_; }

 private:
  std::size_t index(int ix, int iy) const {
    return static_cast<std::size_t>(iy) * nx_ + static_cast<std::size_t>(ix);
  }
  // A line of cells scanned outward: position k is cell (ix0 + k dix, iy0 + k diy).
  struct Line {
    int ix0 = 0;
    int iy0 = 0;
    int dix = 1;
    int diy = 0;
    int length = 0;
    int ix(int k) const { return ix0 + k * dix; }
    int iy(int k) const { return iy0 + k * diy; }
  };
  void scan_line(const Line& line);
  // The new border, or null when borders_ is full (it never is: see the constructor).
  NegativeBorderCell* add_border(int ix, int iy, float depth, BorderKind kind);
  // Border cells of `line` behind `edge` up to fill_m (or to `last_low` with fill_low, whichever
  // is further) and before `next_ground`, of the edge's depth and kind.
  void fill_behind(const Line& line, int edge, int last_low, int next_ground, float depth,
                   BorderKind kind);

  NegativeObstacleParams params_;
  int nx_ = 0;
  int ny_ = 0;
  int max_gap_cells_ = 0;
  int min_hole_cells_ = 0;
  int fill_cells_ = 0;
  int capacity_ = 0;  // of borders_
  // Strip-major (one lateral position after another), so a strip's scan reads contiguous memory.
  std::unique_ptr<std::uint16_t[]> count_;
  std::unique_ptr<float[]> mean_z_;            // mean ground height per cell (0: no ground point)
  std::unique_ptr<float[]> obstacle_top_;      // highest obstacle point per cell (-inf: none)
  std::unique_ptr<std::uint8_t[]> is_border_;  // this frame's borders, so none is sent twice
  std::unique_ptr<NegativeBorderCell[]> borders_;
  int border_count_ = 0;
};

}  // namespace traverse::perception
