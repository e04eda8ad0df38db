// The operator's view of a world model (paper section 6; DESIGN.md section 6): the fused cost and
// each source's cost as separate north-up rasters, so the OCU can show every layer on its own.
#pragma once

#include <algorithm>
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
  }

  std::uint64_t published() const { return message_ ? message_->generation : 0; }

 private:
  rcs::ChannelWriter<msg::MapLayers> out_;
  std::unique_ptr<msg::MapLayers> message_;
  int every_ = 1;
  int tick_ = 0;
};

}  // namespace traverse::mapping::wm
