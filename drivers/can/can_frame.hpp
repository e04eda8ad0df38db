// Our CAN frame: a classic (8-byte) SocketCAN frame with its flags split out and a receive time,
// and its conversion to and from the kernel's `struct can_frame` (kept out of this header).
// DESIGN.md section 5 (the vehicle boundary: SocketCAN raw sockets, classic frames); paper
// section 5 (the LAGR comms interface sends wheel speeds over CAN every 20 ms).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "firmware_like/rcs/time.hpp"

struct can_frame;  // <linux/can.h>; converted in can_frame.cpp only

namespace traverse::drivers::can {

// The kernel's flag bits of can_id (<linux/can.h>), for filters; checked against it in the .cpp.
constexpr std::uint32_t kEffFlag = 0x80000000U;
constexpr std::uint32_t kRtrFlag = 0x40000000U;
constexpr std::uint32_t kErrFlag = 0x20000000U;
constexpr std::uint32_t kInvFilter = 0x20000000U;  // in a filter's id: match when it does not
constexpr std::uint32_t kStandardIdMask = 0x7FFU;
constexpr std::uint32_t kExtendedIdMask = 0x1FFFFFFFU;
constexpr std::uint32_t kErrorClassMask = 0x1FFFFFFFU;
constexpr std::size_t kMaxDataLength = 8;
// sizeof(struct can_frame) (CAN_MTU): what one read or write on a raw CAN socket carries.
constexpr std::size_t kWireFrameSize = 16;

struct CanFrame {
  // Without flag bits. For an error frame: the error class bits (CAN_ERR_* of <linux/can/error.h>).
  std::uint32_t id = 0;
  bool extended = false;
  bool rtr = false;
  bool error = false;
  std::uint8_t dlc = 0;  // 0..8; for a remote frame the requested length
  std::array<std::uint8_t, kMaxDataLength> data{};
  rcs::Nanos timestamp = 0;  // receive time on the caller's time base; 0 when not stamped

  bool operator==(const CanFrame&) const = default;
};

// True when the id fits its format (11 or 29 bits), dlc <= 8 and an error frame is not also remote.
bool is_valid(const CanFrame& frame);

// The kernel's can_id word: id plus EFF/RTR/ERR flag bits.
std::uint32_t raw_can_id(const CanFrame& frame);

// Frame -> kernel image. Bytes beyond dlc and the padding are zero, so the image is deterministic.
// False (out zeroed) when the frame is not valid.
bool to_linux(const CanFrame& frame, ::can_frame& out);

// Kernel image -> frame (timestamp set to `timestamp`). Data beyond len and the data of remote
// frames are dropped, so equal frames compare equal. False when len > 8.
bool from_linux(const ::can_frame& in, rcs::Nanos timestamp, CanFrame& out);

// The same conversions on the raw 16 bytes a socket carries (no <linux/can.h> needed by callers).
bool encode_wire(const CanFrame& frame, std::array<std::byte, kWireFrameSize>& out);
bool decode_wire(const std::array<std::byte, kWireFrameSize>& in, rcs::Nanos timestamp,
                 CanFrame& out);

// Convenience constructors.
CanFrame make_standard_frame(std::uint32_t id, const std::uint8_t* data, std::uint8_t dlc);
CanFrame make_extended_frame(std::uint32_t id, const std::uint8_t* data, std::uint8_t dlc);

}  // namespace traverse::drivers::can
