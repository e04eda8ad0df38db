// Conversion between CanFrame and the kernel's struct can_frame (DESIGN.md section 5).
#include "drivers/can/can_frame.hpp"

#include <linux/can.h>

#include <cstring>

namespace traverse::drivers::can {

static_assert(kEffFlag == CAN_EFF_FLAG && kRtrFlag == CAN_RTR_FLAG && kErrFlag == CAN_ERR_FLAG);
static_assert(kInvFilter == CAN_INV_FILTER);
static_assert(kStandardIdMask == CAN_SFF_MASK && kExtendedIdMask == CAN_EFF_MASK);
static_assert(kErrorClassMask == CAN_ERR_MASK && kMaxDataLength == CAN_MAX_DLEN);
static_assert(kWireFrameSize == sizeof(::can_frame) && kWireFrameSize == CAN_MTU);

bool is_valid(const CanFrame& frame) {
  if (frame.dlc > kMaxDataLength)
    return false;
  if (frame.error)
    return !frame.rtr && frame.id <= kErrorClassMask;
  return frame.id <= (frame.extended ? kExtendedIdMask : kStandardIdMask);
}

std::uint32_t raw_can_id(const CanFrame& frame) {
  if (frame.error)
    return CAN_ERR_FLAG | (frame.id & CAN_ERR_MASK);
  std::uint32_t id =
      frame.extended ? ((frame.id & CAN_EFF_MASK) | CAN_EFF_FLAG) : (frame.id & CAN_SFF_MASK);
  if (frame.rtr)
    id |= CAN_RTR_FLAG;
  return id;
}

bool to_linux(const CanFrame& frame, ::can_frame& out) {
  std::memset(&out, 0, sizeof out);
  if (!is_valid(frame))
    return false;
  out.can_id = raw_can_id(frame);
  out.len = frame.dlc;
  if (!frame.rtr)
    std::memcpy(out.data, frame.data.data(), frame.dlc);
  return true;
}

bool from_linux(const ::can_frame& in, rcs::Nanos timestamp, CanFrame& out) {
  out = CanFrame{};
  out.timestamp = timestamp;
  if (in.len > CAN_MAX_DLEN)
    return false;
  if ((in.can_id & CAN_ERR_FLAG) != 0) {
    out.error = true;
    out.id = in.can_id & CAN_ERR_MASK;
  } else {
    out.extended = (in.can_id & CAN_EFF_FLAG) != 0;
    out.rtr = (in.can_id & CAN_RTR_FLAG) != 0;
    out.id = in.can_id & (out.extended ? CAN_EFF_MASK : CAN_SFF_MASK);
  }
  out.dlc = in.len;
  if (!out.rtr)
    std::memcpy(out.data.data(), in.data, in.len);
  return true;
}

bool encode_wire(const CanFrame& frame, std::array<std::byte, kWireFrameSize>& out) {
  ::can_frame cf;
  const bool ok = to_linux(frame, cf);
  std::memcpy(out.data(), &cf, sizeof cf);
  return ok;
}

bool decode_wire(const std::array<std::byte, kWireFrameSize>& in, rcs::Nanos timestamp,
                 CanFrame& out) {
  ::can_frame cf;
  std::memcpy(&cf, in.data(), sizeof cf);
  return from_linux(cf, timestamp, out);
}

namespace {
CanFrame make_frame(std::uint32_t id, bool extended, const std::uint8_t* data, std::uint8_t dlc) {
  CanFrame f;
  f.id = id;
  f.extended = extended;
  f.dlc = dlc > kMaxDataLength ? static_cast<std::uint8_t>(kMaxDataLength) : dlc;
  if (data != nullptr)
    std::memcpy(f.data.data(), data, f.dlc);
  return f;
}
}  // namespace

CanFrame make_standard_frame(std::uint32_t id, const std::uint8_t* data, std::uint8_t dlc) {
  return make_frame(id, false, data, dlc);
}
CanFrame make_extended_frame(std::uint32_t id, const std::uint8_t* data, std::uint8_t dlc) {
  return make_frame(id, true, data, dlc);
}

}  // namespace traverse::drivers::can
