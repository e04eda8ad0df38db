// The true-traversability raster of a world for the run reports (DESIGN.md section 8: "a report
// ... with pictures of the maps"): World::true_cost sampled on a regular grid, north up, written
// as an 8-bit binary PGM (P5) that any image viewer opens. Start-up / report code: allocates.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "sim/world/world.hpp"

namespace traverse::sim {

struct CostRaster {
  std::size_t cols = 0;
  std::size_t rows = 0;
  double cell = 0.2;
  std::vector<std::uint8_t> cells;  // row 0 is the northern edge (image order)
};

CostRaster true_cost_raster(const World& world, double cell);

// False with `error` set ("path: reason") when the file cannot be written.
bool write_pgm(const std::string& path, const CostRaster& raster, std::string& error);

}  // namespace traverse::sim
