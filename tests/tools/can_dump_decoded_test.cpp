// `traverse can dump IFACE --dbc FILE`: live frames from a socket (a socketpair standing in for
// the CAN interface) printed as candump lines with their signals decoded by the DBC.
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <memory>
#include <sstream>
#include <string>

#include "drivers/vehicle/dbc.hpp"
#include "tests/drivers/can/can_test_peer.hpp"
#include "tools/can_decode_command.hpp"
#include "tools/can_dump_command.hpp"

namespace traverse::drivers::vehicle {
namespace {

TEST(CanDumpDecoded, PrintsSignalsAfterEachFrame) {
  auto dbc = std::make_unique<Dbc>();
  rcs::ConfigError error;
  ASSERT_TRUE(
      dbc->load_file(std::string(TRAVERSE_SOURCE_DIR) + "/tests/fixtures/dbc/motohawk.dbc", error))
      << error.to_string();
  DbcFrameAnnotator annotator(*dbc);

  const auto pair = can::test::make_socket_pair();
  ASSERT_TRUE(can::test::peer_send(
      pair.peer, can::test::raw_frame(0x1F0, {0xC0, 0x06, 0xE0, 0x00, 0x00, 0x00, 0x00, 0x00})));
  ASSERT_TRUE(can::test::peer_send(pair.peer, can::test::raw_frame(0x123, {0x01})));
  ASSERT_TRUE(can::test::peer_send(pair.peer, can::test::raw_frame(0x1F0, {0xC0, 0x06})));

  can::CanDumpOptions options;
  options.interface = "can0";
  options.fd = pair.ours;
  options.max_frames = 3;
  options.seconds = 5.0;
  options.annotator = &annotator;
  std::atomic<bool> stop{false};
  std::ostringstream out;
  std::ostringstream err;
  ASSERT_EQ(can::run_can_dump(options, stop, out, err), 0) << err.str();

  std::istringstream lines(out.str());
  std::string line;
  std::getline(lines, line);
  // candump's own time format: seconds and six digits of microseconds.
  EXPECT_EQ(line.find(')'), line.find('.') + 7) << line;
  EXPECT_NE(line.find(") can0 1F0#C006E00000000000  ExampleMessage  Temperature=250.55 degK  "
                      "AverageRadius=3.2 m  Enable=1 - (Enabled)"),
            std::string::npos)
      << line;
  std::getline(lines, line);
  EXPECT_NE(line.find(" can0 123#01  (unknown id)"), std::string::npos) << line;
  std::getline(lines, line);
  EXPECT_NE(line.find(" can0 1F0#C006  (wrong length)"), std::string::npos) << line;
  ::close(pair.peer);
}

}  // namespace
}  // namespace traverse::drivers::vehicle
