#include "sim/world/true_cost_export.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>

namespace traverse::sim {

CostRaster true_cost_raster(const World& world, double cell) {
  const GridGeometry& g = world.geometry();
  CostRaster raster;
  raster.cell = cell;
  raster.cols = static_cast<std::size_t>(std::floor((g.x_max() - g.x_min) / cell)) + 1;
  raster.rows = static_cast<std::size_t>(std::floor((g.y_max() - g.y_min) / cell)) + 1;
  raster.cells.resize(raster.cols * raster.rows);
  for (std::size_t r = 0; r < raster.rows; ++r) {
    const double y = g.y_max() - cell * static_cast<double>(r);
    for (std::size_t c = 0; c < raster.cols; ++c)
      raster.cells[r * raster.cols + c] =
          world.true_cost(g.x_min + cell * static_cast<double>(c), y);
  }
  return raster;
}

bool write_pgm(const std::string& path, const CostRaster& raster, std::string& error) {
  std::FILE* file = std::fopen(path.c_str(), "wb");
  if (file == nullptr) {
    error = path + ": cannot create (" + std::strerror(errno) + ")";
    return false;
  }
  std::fprintf(file, "P5\n%zu %zu\n255\n", raster.cols, raster.rows);
  const std::size_t written = std::fwrite(raster.cells.data(), 1, raster.cells.size(), file);
  const bool ok = std::fclose(file) == 0 && written == raster.cells.size();
  if (!ok)
    error = path + ": write failed";
  return ok;
}

}  // namespace traverse::sim
