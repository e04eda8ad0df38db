// The operator's confidence and elevation layers (msg::MapSurface, map_layers.hpp; paper section 6,
// issue 27) on a small known world model: known cells in, known values out at their raster
// places, also after the map has scrolled (so the ring's wrap is undone); unknown where nothing
// was seen; and LayerPublisher writes the surface with each layers message, same generation.
#include <gtest/gtest.h>

#include <memory>

#include "firmware_like/msg/map_messages.hpp"
#include "mapping/world_model/map_layers.hpp"
#include "tests/support/local_channel.hpp"

namespace traverse::mapping::wm {
namespace {

using Grid = cells::CellGrid<msg::kLocalGridSize>;

std::size_t raster_index(const Grid& grid, int col, int row) {
  return static_cast<std::size_t>(row - grid.origin_row()) * msg::kLocalGridSize +
         static_cast<std::size_t>(col - grid.origin_col());
}

// Three known cells around world cell (col, row).
void fill_known_cells(Grid& grid, int col, int row) {
  cells::MapCell* a = grid.cell(col, row);
  a->sources[cells::index_of(cells::Source::kStereo)] = {30, 10};
  a->sources[cells::index_of(cells::Source::kColour)] = {60, 90};  // the firmest: 90
  a->ground.add(-1.23f);
  a->ground.add(-1.25f);  // mean -1.24 m
  cells::MapCell* b = grid.cell(col + 1, row);
  b->sources[cells::index_of(cells::Source::kContact)] = {0, 200};
  b->obstacle.add(0.8f);  // obstacle points only: no ground elevation
  cells::MapCell* c = grid.cell(col, row + 1);
  c->ground.add(500.0f);  // beyond i16 centimetres: clamped
}

void expect_known_cells(const Grid& grid, const msg::MapSurface& s, int col, int row) {
  EXPECT_EQ(s.confidence[raster_index(grid, col, row)], 90);
  EXPECT_EQ(s.elevation_cm[raster_index(grid, col, row)], -124);
  EXPECT_EQ(s.confidence[raster_index(grid, col + 1, row)], 200);
  EXPECT_EQ(s.elevation_cm[raster_index(grid, col + 1, row)], msg::kElevationUnknown);
  EXPECT_EQ(s.confidence[raster_index(grid, col, row + 1)], 0) << "heights are not evidence";
  EXPECT_EQ(s.elevation_cm[raster_index(grid, col, row + 1)], 32767);
  EXPECT_EQ(s.confidence[raster_index(grid, col - 1, row)], 0);
  EXPECT_EQ(s.elevation_cm[raster_index(grid, col - 1, row)], msg::kElevationUnknown);
}

TEST(MapSurface, KnownCellsGiveTheirConfidenceAndElevationAtTheirRasterPlace) {
  auto grid = std::make_unique<Grid>(0.2);
  fill_known_cells(*grid, 10, -5);
  auto surface = std::make_unique<msg::MapSurface>();
  write_map_surface(*grid, *surface);
  EXPECT_DOUBLE_EQ(surface->origin_x_m, -20.0);
  EXPECT_DOUBLE_EQ(surface->origin_y_m, -20.0);
  EXPECT_DOUBLE_EQ(surface->cell_size_m, 0.2);
  // World cell (10, -5) is raster column 110, row 95.
  EXPECT_EQ(raster_index(*grid, 10, -5), 95u * 200 + 110);
  expect_known_cells(*grid, *surface, 10, -5);
  int seen = 0;
  for (std::uint8_t c : surface->confidence)
    seen += c > 0;
  EXPECT_EQ(seen, 2);
}

TEST(MapSurface, AScrolledMapIsUnwrapped) {
  auto grid = std::make_unique<Grid>(0.2);
  // Move the window 7.3 m east and 3.1 m north: the ring's storage no longer starts at column 0.
  ASSERT_TRUE(grid->scroll_to(7.3, 3.1));
  ASSERT_NE(grid->origin_col(), -100);
  fill_known_cells(*grid, 60, 40);
  auto surface = std::make_unique<msg::MapSurface>();
  write_map_surface(*grid, *surface);
  EXPECT_DOUBLE_EQ(surface->origin_x_m, grid->origin_x());
  expect_known_cells(*grid, *surface, 60, 40);
}

TEST(MapSurface, IsPublishedWithEveryLayersMessage) {
  auto grid = std::make_unique<Grid>(0.6);
  fill_known_cells(*grid, 0, 0);
  test::LocalChannel<msg::MapLayers> layers;
  test::LocalChannel<msg::MapSurface> surfaces;
  LayerPublisher publisher;
  publisher.bind(layers.writer(), 2, msg::MapLevel::kWm2, msg::MapFrame::kGlobal);
  publisher.bind_surface(surfaces.writer());
  auto got = std::make_unique<msg::MapSurface>();
  rcs::ChannelReader<msg::MapSurface> reader = surfaces.reader();
  publisher.cycle(*grid, 100, 11, false);
  EXPECT_FALSE(reader.read(*got).is_new()) << "every second cycle";
  publisher.cycle(*grid, 200, 11, false);
  ASSERT_TRUE(reader.read(*got).is_new());
  EXPECT_EQ(got->generation, 1u);
  EXPECT_EQ(got->stamp_ns, 200);
  EXPECT_EQ(got->level, msg::MapLevel::kWm2);
  EXPECT_EQ(got->frame, msg::MapFrame::kGlobal);
  EXPECT_EQ(got->utm_zone, 11);
  EXPECT_EQ(got->north, 0);
  EXPECT_DOUBLE_EQ(got->cell_size_m, 0.6);
  expect_known_cells(*grid, *got, 0, 0);
  auto layer = std::make_unique<msg::MapLayers>();
  ASSERT_TRUE(layers.reader().read(*layer).is_new());
  EXPECT_EQ(layer->generation, got->generation);
  EXPECT_EQ(publisher.published(), 1u);
}

}  // namespace
}  // namespace traverse::mapping::wm
