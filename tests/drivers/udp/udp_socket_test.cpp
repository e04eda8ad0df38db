// UdpSocket tests (DESIGN.md section 5, UDP over loopback): endpoint parsing, non-blocking send
// and receive on 127.0.0.1 with ephemeral ports, truncation, zero allocations per datagram.
#include <gtest/gtest.h>

#include <array>
#include <cerrno>
#include <cstring>

#include "drivers/udp/udp_socket.hpp"
#include "tests/support/alloc_guard.hpp"

namespace traverse::drivers::udp {
namespace {

const UdpEndpoint kAnyLoopbackPort{kLoopbackAddress, 0};

TEST(UdpEndpoint, Parses) {
  UdpEndpoint e;
  ASSERT_TRUE(parse_endpoint("127.0.0.1:5000", e));
  EXPECT_EQ(e, (UdpEndpoint{0x7F000001u, 5000}));
  ASSERT_TRUE(parse_endpoint("localhost:0", e));
  EXPECT_EQ(e, (UdpEndpoint{kLoopbackAddress, 0}));
  ASSERT_TRUE(parse_endpoint("192.168.10.255:65535", e));
  EXPECT_EQ(e, (UdpEndpoint{0xC0A80AFFu, 65535}));
  ASSERT_TRUE(parse_endpoint("0.0.0.0:1", e));
  EXPECT_EQ(e, (UdpEndpoint{0, 1}));
  for (const char* bad : {"", "127.0.0.1", "127.0.0.1:", ":5000", "127.0.0:5000", "127.0.0.1.1:5",
                          "256.0.0.1:5", "127.0.0.01:5", "127.0.0.1:65536", "127.0.0.1:-1",
                          "127.0.0.1:5x", "example.com:80", "1.2.3.4 :5", "LOCALHOST:5"}) {
    EXPECT_FALSE(parse_endpoint(bad, e)) << bad;
  }
}

// The channel placement check (rcs::valid_udp_peer_endpoint) must accept exactly what this driver
// can open, apart from port 0, which binds but names no peer. One list, both functions.
TEST(UdpEndpoint, PlacementRuleMatchesTheDriver) {
  struct Case {
    const char* text;
    bool driver;     // parse_endpoint
    bool placement;  // rcs::valid_udp_peer_endpoint
  };
  constexpr Case kCases[] = {
      {"127.0.0.1:7000", true, true},    {"localhost:7000", true, true},
      {"10.0.0.2:7400", true, true},     {"0.0.0.0:1", true, true},
      {"1.2.3.4:65535", true, true},     {"127.0.0.1:0", true, false},
      {"localhost:0", true, false},      {"ocu.local:7000", false, false},
      {"ocu-laptop:7000", false, false}, {"example.com:80", false, false},
      {"127.0.0.1:65536", false, false}, {"127.0.0.1:07000", false, false},
      {"127.0.0.1", false, false},       {":7000", false, false},
      {"256.1.1.1:7000", false, false},  {"LOCALHOST:7000", false, false},
  };
  for (const Case& c : kCases) {
    UdpEndpoint e;
    EXPECT_EQ(parse_endpoint(c.text, e), c.driver) << c.text;
    EXPECT_EQ(rcs::valid_udp_peer_endpoint(c.text), c.placement) << c.text;
  }
}

TEST(UdpEndpoint, Formats) {
  std::array<char, 22> text{};
  EXPECT_EQ(format_endpoint(UdpEndpoint{0xFFFFFFFFu, 65535}, text), 21u);
  EXPECT_STREQ(text.data(), "255.255.255.255:65535");
  EXPECT_EQ(format_endpoint(UdpEndpoint{kLoopbackAddress, 0}, text), 11u);
  EXPECT_STREQ(text.data(), "127.0.0.1:0");
  EXPECT_EQ(format_endpoint(UdpEndpoint{0xFFFFFFFFu, 65535}, std::span(text).first(21)), 0u);
}

TEST(UdpSocket, OpenReportsErrorsAsValues) {
  UdpSocket s;
  EXPECT_EQ(s.open("nonsense").error, UdpOpenError::kBadEndpoint);
  EXPECT_FALSE(s.is_open());
  // 192.0.2.1 (TEST-NET-1) is not an address of this machine.
  const UdpOpenResult r = s.open("192.0.2.1:0");
  EXPECT_EQ(r.error, UdpOpenError::kBind);
  EXPECT_EQ(r.errno_value, EADDRNOTAVAIL);
  ASSERT_TRUE(s.open("localhost:0").ok());
  UdpSocket taken;
  const std::uint16_t port = s.local_endpoint().port;
  const UdpOpenResult again = taken.open(UdpEndpoint{kLoopbackAddress, port});
  EXPECT_EQ(again.error, UdpOpenError::kBind);
  EXPECT_EQ(again.errno_value, EADDRINUSE);
  std::array<std::byte, 8> buffer{};
  EXPECT_EQ(taken.receive(buffer).status, UdpStatus::kNotOpen);
  EXPECT_EQ(taken.send_to(buffer, s.local_endpoint()).status, UdpStatus::kNotOpen);
  EXPECT_STREQ(to_string(UdpOpenError::kBind), "bind() failed");
}

TEST(UdpSocket, SendsAndReceivesOverLoopback) {
  UdpSocket a;
  UdpSocket b;
  ASSERT_TRUE(a.open(kAnyLoopbackPort).ok());
  ASSERT_TRUE(b.open(kAnyLoopbackPort).ok());
  EXPECT_EQ(a.local_endpoint().address, kLoopbackAddress);
  EXPECT_NE(a.local_endpoint().port, 0);

  std::array<std::byte, 64> buffer{};
  EXPECT_EQ(b.receive(buffer).status, UdpStatus::kWouldBlock);  // non-blocking: nothing yet

  const char text[] = "hello, board two";
  const UdpIoResult sent = a.send_to(std::as_bytes(std::span(text)), b.local_endpoint());
  ASSERT_EQ(sent.status, UdpStatus::kOk);
  EXPECT_EQ(sent.bytes, sizeof(text));
  const UdpIoResult got = b.receive(buffer);
  ASSERT_EQ(got.status, UdpStatus::kOk);
  EXPECT_EQ(got.bytes, sizeof(text));
  EXPECT_EQ(got.peer, a.local_endpoint());
  EXPECT_EQ(std::memcmp(buffer.data(), text, sizeof(text)), 0);

  // A datagram longer than the buffer is reported with its real size, and its tail is gone.
  ASSERT_EQ(a.send_to(std::as_bytes(std::span(text)), b.local_endpoint()).status, UdpStatus::kOk);
  const UdpIoResult cut = b.receive(std::span(buffer).first(4));
  EXPECT_EQ(cut.status, UdpStatus::kTruncated);
  EXPECT_EQ(cut.bytes, sizeof(text));
  EXPECT_EQ(b.receive(buffer).status, UdpStatus::kWouldBlock);

  // Zero-length datagrams are datagrams too.
  ASSERT_EQ(a.send_to({}, b.local_endpoint()).status, UdpStatus::kOk);
  const UdpIoResult empty = b.receive(buffer);
  EXPECT_EQ(empty.status, UdpStatus::kOk);
  EXPECT_EQ(empty.bytes, 0u);

  EXPECT_EQ(a.counters().sent, 3u);
  EXPECT_EQ(a.counters().sent_bytes, 2 * sizeof(text));
  EXPECT_EQ(b.counters().received, 3u);
  EXPECT_EQ(b.counters().receive_truncated, 1u);

  UdpSocket moved = std::move(b);
  EXPECT_FALSE(b.is_open());  // NOLINT(bugprone-use-after-move): moved-from state is specified
  EXPECT_TRUE(moved.is_open());
  EXPECT_EQ(moved.counters().received, 3u);
}

TEST(UdpSocket, SendAndReceiveDoNotAllocate) {
  ASSERT_TRUE(test::allocation_counting_active());
  UdpSocket a;
  UdpSocket b;
  ASSERT_TRUE(a.open(kAnyLoopbackPort).ok());
  ASSERT_TRUE(b.open(kAnyLoopbackPort).ok());
  std::array<std::byte, 256> out{};
  std::array<std::byte, 512> in{};
  for (std::size_t i = 0; i < out.size(); ++i)
    out[i] = static_cast<std::byte>(i);
  std::uint64_t received = 0;
  const auto allocations = test::allocations_in_steady_state(5, 500, [&] {
    a.send_to(out, b.local_endpoint());
    const UdpIoResult r = b.receive(in);
    received += r.status == UdpStatus::kOk && r.bytes == out.size() ? 1 : 0;
    b.receive(in);  // would block
  });
  EXPECT_EQ(allocations, 0u);
  EXPECT_EQ(received, 505u);
}

}  // namespace
}  // namespace traverse::drivers::udp
