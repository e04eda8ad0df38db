// The channel placement file loader (DESIGN.md section 4; the role of NML's buffer and process
// lines, paper section 2.1): which channels exist, what they carry and where they live. Start-up
// code only. See docs/config.md.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "firmware_like/rcs/channel_spec.hpp"
#include "firmware_like/rcs/config_file.hpp"
#include "firmware_like/rcs/message_type.hpp"

namespace traverse::rcs {

// Channel names: [a-z0-9_.], 1..kMaxChannelNameLength characters.
constexpr std::size_t kMaxChannelNameLength = 31;
constexpr std::uint32_t kMaxChannelSlots = 4096;
constexpr std::uint32_t kDefaultLatestSlots = 2;

// `types` are the message types this program knows (name, id, size). On success `out` holds
// every channel in file order; on failure `out` is unchanged and `error` says what and where.
bool load_channel_placement(const std::string& path, std::span<const MessageTypeInfo> types,
                            ChannelPlacement& out, ConfigError& error);
bool parse_channel_placement(std::string_view text, const std::string& source_name,
                             std::span<const MessageTypeInfo> types, ChannelPlacement& out,
                             ConfigError& error);

// ---- sharing a placement with other processes (docs/channels.md "Sharing every channel") ----
//
// The one rule by which a program puts every channel of its placement into shared memory, so a
// separate process (the operator station, a diagnostics tool) can attach read-only and never
// stall a cycle (paper section 6; DESIGN.md section 4). The channel named C becomes storage shm
// with endpoint "/traverse-vehicle.C", or "/traverse-vehicle.C.I" with instance I. A channel name
// is already made of shm-name characters ([a-z0-9_.]), so the mapping is the identity; a name
// with any other character (only a placement built in code can have one) is refused, never
// rewritten, so two channels can never map to one segment. The instance tells apart two vehicle
// images on one machine (hardware-in-the-loop runs, the board split's processes).
constexpr std::string_view kSharedChannelPrefix = "/traverse-vehicle.";
constexpr std::size_t kMaxShareInstanceLength = 64;

// An instance is 1..kMaxShareInstanceLength of [A-Za-z0-9_-] (no '.', which separates it).
bool valid_share_instance(std::string_view instance);
// The endpoint of `channel` by the rule above, or "" when the channel name or the instance
// cannot be mapped (instance "" is none).
std::string shared_channel_endpoint(std::string_view channel, std::string_view instance);
// Every local or shm channel of `placement` becomes shm at shared_channel_endpoint(); udp
// channels keep their storage (their endpoint names the peer board). On failure `placement` is
// unchanged and `error` names the channel (or the instance) and why.
bool share_channels(ChannelPlacement& placement, std::string_view instance, std::string& error);

}  // namespace traverse::rcs
