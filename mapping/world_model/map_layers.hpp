// The operator's view of a world model (paper section 6; DESIGN.md section 6): the fused cost and
// each source's cost as separate north-up rasters, so the OCU can show every layer on its own, and
// beside them (msg::MapSurface) the fused confidence and the ground elevation of every cell.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <span>

#include "firmware_like/msg/map_messages.hpp"
#include "firmware_like/rcs/channel.hpp"
#include "firmware_like/rcs/time.hpp"
#include "mapping/cells/map_update.hpp"

namespace traverse::mapping::wm {

static_assert(cells::kSourceCount + 1 == msg::kMapLayerCount, "one layer per source plus fused");

// Writes the layers of `grid` into `out` (cells and origin; the caller stamps and counts).
template <int kSize>
void write_map_layers(const cells::CellGrid<kSize>& grid, msg::MapLayers& out) {
  static_assert(kSize == msg::kLocalGridSize, "MapLayers holds 200 x 200 layers");
  using Layer = std::span<Cost, cells::CellGrid<kSize>::kCells>;
  grid.write_raster(Layer(out.cells[msg::kMapLayerFused]), cells::fused_cost);
  for (int s = 0; s < cells::kSourceCount; ++s) {
    const auto source_cost = [s](const cells::MapCell& cell) {
      const cells::SourceEvidence& e = cell.sources[static_cast<std::size_t>(s)];
      return e.confidence > 0 ? e.cost : kCostUnknown;
    };
    grid.write_raster(Layer(out.cells[1 + s]), source_cost);
  }
  out.origin_x_m = grid.origin_x();
  out.origin_y_m = grid.origin_y();
  out.cell_size_m = grid.cell_size();
}

// A cell's fused confidence for the operator: the firmest evidence any source has in it.
inline std::uint8_t fused_confidence(const cells::MapCell& cell) {
  std::uint8_t firmest = 0;
  for (const cells::SourceEvidence& e : cell.sources)
    firmest = std::max(firmest, e.confidence);
  return firmest;
}

// A cell's ground elevation in centimetres (rounded, clamped), or msg::kElevationUnknown when no
// ground point has reached it.
inline std::int16_t elevation_cm(const cells::MapCell& cell) {
  if (cell.ground.count == 0)
    return msg::kElevationUnknown;
  const float cm = std::round(cell.ground.mean * 100.0f);
  return static_cast<std::int16_t>(std::clamp(cm, -32767.0f, 32767.0f));
}

// Writes the confidence and elevation rasters of `grid` into `out` (and its origin).
template <int kSize>
void write_map_surface(const cells::CellGrid<kSize>& grid, msg::MapSurface& out) {
  static_assert(kSize == msg::kLocalGridSize, "MapSurface holds 200 x 200 layers");
  constexpr std::size_t kCells = cells::CellGrid<kSize>::kCells;
  grid.write_raster_as(std::span<std::uint8_t, kCells>(out.confidence), fused_confidence);
  grid.write_raster_as(std::span<std::int16_t, kCells>(out.elevation_cm), elevation_cm);
  out.origin_x_m = grid.origin_x();
  out.origin_y_m = grid.origin_y();
  out.cell_size_m = grid.cell_size();
}

// Publishes a node's layers every N cycles on an optional channel (the message is 240 KB, so the
// operator gets it at a low rate, not every cycle). Unbound, it does nothing.
class LayerPublisher {
 public:
  // Start-up: takes the message buffer.
  void bind(rcs::ChannelWriter<msg::MapLayers> out, int every_n_cycles, msg::MapLevel level,
            msg::MapFrame frame) {
    out_ = out;
    every_ = std::max(1, every_n_cycles);
    message_ = std::make_unique<msg::MapLayers>();
    message_->level = level;
    message_->frame = frame;
  }
  // Start-up, optional, after bind(): the confidence and elevation (msg::MapSurface, 120 KB) with
  // every layers message.
  void bind_surface(rcs::ChannelWriter<msg::MapSurface> out) {
    surface_out_ = out;
    surface_ = std::make_unique<msg::MapSurface>();
    if (message_) {
      surface_->level = message_->level;
      surface_->frame = message_->frame;
    }
  }

  // Called once per node cycle after the map was updated.
  template <int kSize>
  void cycle(const cells::CellGrid<kSize>& grid, rcs::Nanos now, int utm_zone = 0,
             bool north = true) {
    if (!message_ || ++tick_ < every_)
      return;
    tick_ = 0;
    write_map_layers(grid, *message_);
    message_->stamp_ns = now;
    message_->utm_zone = static_cast<std::uint8_t>(utm_zone);
    message_->north = north ? 1 : 0;
    ++message_->generation;
    out_.write(*message_);
    if (surface_) {
      write_map_surface(grid, *surface_);
      surface_->stamp_ns = now;
      surface_->generation = message_->generation;
      surface_->utm_zone = message_->utm_zone;
      surface_->north = message_->north;
      surface_out_.write(*surface_);
    }
  }

  std::uint64_t published() const { return message_ ? message_->generation : 0; }

 private:
  rcs::ChannelWriter<msg::MapLayers> out_;
  std::unique_ptr<msg::MapLayers> message_;
  rcs::ChannelWriter<msg::MapSurface> surface_out_;
  std::unique_ptr<msg::MapSurface> surface_;
  int every_ = 1;
  int tick_ = 0;
};

}  // namespace traverse::mapping::wm
