// The world-model nodes' module verbs (paper section 2: commands go down with the RCS serial
// handshake; DESIGN.md section 1: the supervisor commands "save maps, clear maps"). They follow
// rcs::CommandVerb::kFirstModuleVerb. A map verb completes at once (DONE or ERROR) and does not
// stop the map upkeep of a started node: only kStop does that.
#pragma once

#include <cstdint>

#include "firmware_like/rcs/kernel_messages.hpp"

namespace traverse::mapping::wm {

constexpr std::uint16_t kFirstWmVerb =
    static_cast<std::uint16_t>(rcs::CommandVerb::kFirstModuleVerb);
// WM2: write the remembered map to the configured file (atomic replace). WM1 refuses it.
constexpr rcs::CommandVerb kSaveMap = static_cast<rcs::CommandVerb>(kFirstWmVerb + 0);
// WM1 and WM2: forget the map (WM2 also empties its remembered map, not the file).
constexpr rcs::CommandVerb kClearMap = static_cast<rcs::CommandVerb>(kFirstWmVerb + 1);

// NodeStatus::error_code of a refused or failed map verb.
enum class WmError : std::uint32_t {
  kNone = 0,
  kNoMapFile = 1,   // kSaveMap without a configured map_file
  kNoPoseYet = 2,   // kSaveMap before the first valid global pose: no map to save
  kSaveFailed = 3,  // the file could not be written (see Wm2Node::last_save())
  kNotSupported = 4,
};

}  // namespace traverse::mapping::wm
