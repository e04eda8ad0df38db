// The demo board's message types (docs/demo.md): every type the vehicle knows
// (firmware_like/msg/known_types.hpp: kernel and catalog) plus the demo's own
// (demo_messages.hpp), as the one name/id/size table its placement file (config/demo/channels.toml)
// and `traverse watch` are read against. The production catalog stays free of demo types.
#pragma once

#include <span>

#include "firmware_like/boards/demo/demo_messages.hpp"
#include "firmware_like/msg/known_types.hpp"

namespace traverse::boards {

inline constexpr auto& kDemoMessageTypes =
    kKnownMessageTypesWith<DemoSample, DemoEstimate, DemoDecision>;
static_assert(ids_and_names_unique(kDemoMessageTypes),
              "a demo message's id or name is taken by the catalog: renumber the demo's");

inline std::span<const rcs::MessageTypeInfo> demo_message_types() {
  return kDemoMessageTypes;
}

}  // namespace traverse::boards
