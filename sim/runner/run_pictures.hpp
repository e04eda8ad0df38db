// The run report's pictures (issue: closed loop; DESIGN.md section 8: "a report ... with pictures
// of the maps and the path"): WM1 and WM2 with the driven and planned paths, and the course's
// true traversability with the driven path, as PNG. Costs are coloured green (free) through
// yellow to red (least traversable), unknown grey, lethal black. OpenCV stays in the .cpp.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string>

namespace traverse::runner {

// A north-up cost raster: cell (col, row) covers x in [origin_x + col * cell, + cell) and, when
// row0_south, y in [origin_y + row * cell, + cell); else row 0 is the northern edge at origin_y.
struct CostPicture {
  std::span<const std::uint8_t> cells;
  int cols = 0;
  int rows = 0;
  double origin_x = 0.0;
  double origin_y = 0.0;
  double cell_m = 0.2;
  bool row0_south = true;
};

struct PicturePath {
  std::span<const std::array<double, 2>> points;  // in the raster's frame
  std::array<std::uint8_t, 3> bgr;
  int thickness = 1;
};

struct PictureMark {
  double x = 0.0;
  double y = 0.0;
  std::array<std::uint8_t, 3> bgr;
};

// Writes `path` (PNG), each cell scaled to at least `min_pixels_per_cell`; false with `error`.
bool write_cost_picture(const std::string& path, const CostPicture& map,
                        std::span<const PicturePath> paths, std::span<const PictureMark> marks,
                        const std::string& title, int min_pixels_per_cell, std::string& error);

}  // namespace traverse::runner
