// A regular raster over the course area (DESIGN.md section 8): the height field and the material
// and vegetation maps share one geometry. Values sit on the grid nodes x_min + i * cell, so a
// bilinear lookup between four nodes is exact for planes. Sized once at start-up.
#pragma once

#include <cstddef>
#include <vector>

namespace traverse::sim {

struct GridGeometry {
  double x_min = 0.0;
  double y_min = 0.0;
  double cell = 0.1;
  std::size_t cols = 0;  // nodes along x
  std::size_t rows = 0;  // nodes along y

  double x_max() const { return x_min + cell * static_cast<double>(cols - 1); }
  double y_max() const { return y_min + cell * static_cast<double>(rows - 1); }
  bool contains(double x, double y) const {
    return cols > 0 && x >= x_min && y >= y_min && x <= x_max() && y <= y_max();
  }
  std::size_t index(std::size_t col, std::size_t row) const { return row * cols + col; }
  // The nearest node, clamped to the grid.
  std::size_t nearest(double x, double y) const;
};

template <class T>
class Grid {
 public:
  void reset(const GridGeometry& geometry, T fill) {
    geometry_ = geometry;
    values_.assign(geometry.cols * geometry.rows, fill);
  }
  const GridGeometry& geometry() const { return geometry_; }
  T& at(std::size_t col, std::size_t row) { return values_[geometry_.index(col, row)]; }
  const T& at(std::size_t col, std::size_t row) const { return values_[geometry_.index(col, row)]; }
  const T& nearest(double x, double y) const { return values_[geometry_.nearest(x, y)]; }
  std::size_t size() const { return values_.size(); }

 private:
  GridGeometry geometry_;
  std::vector<T> values_;
};

}  // namespace traverse::sim
