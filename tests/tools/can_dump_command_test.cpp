// `traverse can dump`: prints candump lines from a descriptor, and fails clearly (interface name
// and errno text) when the interface does not exist. DESIGN.md section 5.
#include "tools/can_dump_command.hpp"

#include <errno.h>
#include <gtest/gtest.h>
#include <linux/can.h>
#include <unistd.h>

#include <cstring>
#include <sstream>
#include <string>

#include "tests/drivers/can/can_test_peer.hpp"

namespace traverse::drivers::can {
namespace {

TEST(CanDump, MissingInterfaceFailsWithItsNameAndTheErrnoText) {
  CanDumpOptions options;
  options.interface = "nosuchcan0";
  options.seconds = 1.0;
  std::atomic<bool> stop{false};
  std::ostringstream out;
  std::ostringstream err;
  EXPECT_EQ(run_can_dump(options, stop, out, err), 1);
  EXPECT_TRUE(out.str().empty());
  const std::string message = err.str();
  EXPECT_NE(message.find("nosuchcan0"), std::string::npos) << message;
  bool has_errno_text = false;
  for (int e : {ENODEV, EAFNOSUPPORT, EPERM, EACCES})
    has_errno_text |= message.find(std::strerror(e)) != std::string::npos;
  EXPECT_TRUE(has_errno_text) << message;
}

TEST(CanDump, PrintsFramesAsCandumpLinesUpToMaxFrames) {
  const auto pair = test::make_socket_pair();
  ASSERT_TRUE(test::peer_send(pair.peer, test::raw_frame(0x044, {0x2A, 0x36})));
  ASSERT_TRUE(test::peer_send(pair.peer, test::raw_frame(0x18FEF100U | CAN_EFF_FLAG, {1})));
  ::can_frame rtr = test::raw_frame(0x123U | CAN_RTR_FLAG, {});
  rtr.len = 2;
  ASSERT_TRUE(test::peer_send(pair.peer, rtr));
  ASSERT_TRUE(test::peer_send(pair.peer, test::raw_frame(0x555, {})));  // beyond max_frames
  CanDumpOptions options;
  options.interface = "can0";
  options.fd = pair.ours;
  options.max_frames = 3;
  options.seconds = 5.0;
  std::atomic<bool> stop{false};
  std::ostringstream out;
  std::ostringstream err;
  EXPECT_EQ(run_can_dump(options, stop, out, err), 0) << err.str();
  std::istringstream lines(out.str());
  std::string line;
  std::vector<std::string> tails;
  while (std::getline(lines, line)) {
    ASSERT_EQ(line.front(), '(') << line;
    tails.push_back(line.substr(line.find(')') + 1));
  }
  EXPECT_EQ(tails,
            (std::vector<std::string>{" can0 044#2A36", " can0 18FEF100#01", " can0 123#R2"}));
  ::close(pair.peer);
}

TEST(CanDump, StopsWhenAsked) {
  const auto pair = test::make_socket_pair();
  CanDumpOptions options;
  options.interface = "can0";
  options.fd = pair.ours;
  std::atomic<bool> stop{true};
  std::ostringstream out;
  std::ostringstream err;
  EXPECT_EQ(run_can_dump(options, stop, out, err), 0);
  EXPECT_TRUE(out.str().empty());
  ::close(pair.peer);
}

}  // namespace
}  // namespace traverse::drivers::can
