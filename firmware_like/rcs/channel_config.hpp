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

}  // namespace traverse::rcs
