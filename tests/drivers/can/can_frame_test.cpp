// CanFrame <-> struct can_frame conversion (DESIGN.md section 5).
#include "drivers/can/can_frame.hpp"

#include <gtest/gtest.h>
#include <linux/can.h>
#include <linux/can/error.h>

#include <cstring>

#include "tests/support/alloc_guard.hpp"

namespace traverse::drivers::can {
namespace {

TEST(CanFrame, StandardFrameToLinux) {
  const std::uint8_t data[] = {0x2A, 0x36, 0x6C};
  const CanFrame f = make_standard_frame(0x044, data, 3);
  ::can_frame cf;
  ASSERT_TRUE(to_linux(f, cf));
  EXPECT_EQ(cf.can_id, 0x044U);
  EXPECT_EQ(cf.len, 3);
  EXPECT_EQ(cf.data[0], 0x2A);
  EXPECT_EQ(cf.data[2], 0x6C);
  EXPECT_EQ(cf.data[3], 0);  // beyond dlc: zero, so images are deterministic
}

TEST(CanFrame, ExtendedRemoteAndErrorFlags) {
  CanFrame f = make_extended_frame(0x1ABCDEF0, nullptr, 0);
  f.rtr = true;
  f.dlc = 4;
  ::can_frame cf;
  ASSERT_TRUE(to_linux(f, cf));
  EXPECT_EQ(cf.can_id, 0x1ABCDEF0U | CAN_EFF_FLAG | CAN_RTR_FLAG);
  EXPECT_EQ(cf.len, 4);

  CanFrame e;
  e.error = true;
  e.id = CAN_ERR_BUSOFF;
  e.dlc = CAN_ERR_DLC;
  ASSERT_TRUE(to_linux(e, cf));
  EXPECT_EQ(cf.can_id, CAN_ERR_FLAG | CAN_ERR_BUSOFF);
}

TEST(CanFrame, FromLinuxSplitsFlagsAndStamps) {
  ::can_frame cf{};
  cf.can_id = 0x00000123U | CAN_EFF_FLAG;
  cf.len = 2;
  cf.data[0] = 0xDE;
  cf.data[1] = 0xAD;
  cf.data[5] = 0x77;  // beyond len: dropped
  CanFrame f;
  ASSERT_TRUE(from_linux(cf, 42, f));
  EXPECT_EQ(f.id, 0x123U);
  EXPECT_TRUE(f.extended);
  EXPECT_FALSE(f.rtr);
  EXPECT_FALSE(f.error);
  EXPECT_EQ(f.dlc, 2);
  EXPECT_EQ(f.data[1], 0xAD);
  EXPECT_EQ(f.data[5], 0);
  EXPECT_EQ(f.timestamp, 42);

  cf.can_id = CAN_ERR_FLAG | CAN_ERR_CRTL;
  cf.len = 8;
  ASSERT_TRUE(from_linux(cf, 0, f));
  EXPECT_TRUE(f.error);
  EXPECT_EQ(f.id, CAN_ERR_CRTL);

  cf.len = 9;
  EXPECT_FALSE(from_linux(cf, 0, f));
}

TEST(CanFrame, RoundTripThroughWireImage) {
  const std::uint8_t data[] = {1, 2, 3, 4, 5, 6, 7, 8};
  for (CanFrame f : {make_standard_frame(0x7FF, data, 8), make_extended_frame(0x1FFFFFFF, data, 5),
                     make_standard_frame(0, nullptr, 0)}) {
    f.timestamp = 7;
    std::array<std::byte, kWireFrameSize> wire{};
    ASSERT_TRUE(encode_wire(f, wire));
    CanFrame back;
    ASSERT_TRUE(decode_wire(wire, 7, back));
    EXPECT_EQ(back, f);
  }
}

TEST(CanFrame, InvalidFramesRejected) {
  ::can_frame cf;
  EXPECT_FALSE(to_linux(make_standard_frame(0x800, nullptr, 0), cf));  // 12 bits in an 11-bit id
  EXPECT_FALSE(to_linux(make_extended_frame(0x20000000, nullptr, 0), cf));
  CanFrame f;
  f.dlc = 9;
  EXPECT_FALSE(is_valid(f));
  f.dlc = 0;
  f.error = true;
  f.rtr = true;
  EXPECT_FALSE(is_valid(f));
}

TEST(CanFrame, ConversionDoesNotAllocate) {
  const std::uint8_t data[] = {1, 2, 3};
  const CanFrame f = make_extended_frame(0x18FEF100, data, 3);
  CanFrame back;
  ::can_frame cf;
  EXPECT_EQ(test::allocations_in_steady_state(2, 100,
                                              [&] {
                                                to_linux(f, cf);
                                                from_linux(cf, 1, back);
                                              }),
            0U);
  EXPECT_EQ(back.id, f.id);
}

}  // namespace
}  // namespace traverse::drivers::can
