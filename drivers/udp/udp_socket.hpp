// Non-blocking IPv4 UDP socket for OCU telemetry and channel bridges between boards
// (DESIGN.md sections 4 and 5: "UDP: OCU telemetry and commands, channel bridges"). Addresses are
// resolved once at start-up; send and receive use caller buffers and never allocate or block.
// See docs/udp.md.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

#include "firmware_like/rcs/endpoint.hpp"

namespace traverse::drivers::udp {

// An IPv4 address and port, both in host byte order.
struct UdpEndpoint {
  std::uint32_t address = 0;
  std::uint16_t port = 0;
  bool operator==(const UdpEndpoint&) const = default;
};

constexpr std::uint32_t kLoopbackAddress = rcs::kLoopbackAddress;  // 127.0.0.1

// Parses "a.b.c.d:port" or "localhost:port" (port 0..65535; 0 binds an ephemeral port). No DNS:
// a robot must not stall at start-up on a name server. Start-up only, but allocation-free anyway.
// The rule is rcs::parse_ipv4_endpoint (firmware_like/rcs/endpoint.hpp), which the channel
// placement loader also applies, so a placement never names an endpoint this cannot open.
bool parse_endpoint(std::string_view text, UdpEndpoint& out);
// Writes "a.b.c.d:port" with a terminating NUL into `out` (22 bytes is always enough); returns the
// length, or 0 when `out` is too small.
std::size_t format_endpoint(const UdpEndpoint& endpoint, std::span<char> out);

enum class UdpOpenError : std::uint8_t {
  kOk,
  kBadEndpoint,  // not "a.b.c.d:port" or "localhost:port"
  kSocket,       // socket() failed
  kOption,       // setsockopt() failed
  kBind,         // bind() failed (address in use, not a local address)
};
const char* to_string(UdpOpenError error);

struct UdpOpenResult {
  UdpOpenError error = UdpOpenError::kOk;
  int errno_value = 0;
  bool ok() const { return error == UdpOpenError::kOk; }
};

struct UdpSocketOptions {
  int receive_buffer_bytes = 0;  // SO_RCVBUF; 0 keeps the system default
  int send_buffer_bytes = 0;     // SO_SNDBUF; 0 keeps the system default
  bool reuse_address = false;    // SO_REUSEADDR
};

enum class UdpStatus : std::uint8_t {
  kOk,
  kWouldBlock,  // nothing to receive, or the send buffer is full: try next cycle
  kTruncated,   // receive: the datagram was longer than the buffer (bytes = its real size)
  kError,       // see errno_value
  kNotOpen,
};
const char* to_string(UdpStatus status);

struct UdpIoResult {
  UdpStatus status = UdpStatus::kOk;
  int errno_value = 0;
  std::size_t bytes = 0;  // sent, or received (the full datagram size when kTruncated)
  UdpEndpoint peer{};     // receive: where it came from
};

struct UdpCounters {
  std::uint64_t sent = 0;
  std::uint64_t sent_bytes = 0;
  std::uint64_t send_would_block = 0;
  std::uint64_t send_errors = 0;
  std::uint64_t received = 0;
  std::uint64_t received_bytes = 0;
  std::uint64_t receive_truncated = 0;
  std::uint64_t receive_errors = 0;
};

// Owns one socket descriptor; move-only. All operations are non-blocking.
class UdpSocket {
 public:
  UdpSocket() = default;
  ~UdpSocket();
  UdpSocket(UdpSocket&& other) noexcept;
  UdpSocket& operator=(UdpSocket&& other) noexcept;
  UdpSocket(const UdpSocket&) = delete;
  UdpSocket& operator=(const UdpSocket&) = delete;

  // Start-up: creates the socket and binds it (closing any previous one). Loopback by default.
  UdpOpenResult open(const UdpEndpoint& local, const UdpSocketOptions& options = {});
  UdpOpenResult open(std::string_view local, const UdpSocketOptions& options = {});
  void close();
  bool is_open() const { return fd_ >= 0; }
  int fd() const { return fd_; }
  // The bound address; with port 0 requested, the port the system chose.
  UdpEndpoint local_endpoint() const { return local_; }

  // Cycle path: one datagram each, never blocking, never allocating.
  UdpIoResult send_to(std::span<const std::byte> datagram, const UdpEndpoint& to);
  UdpIoResult receive(std::span<std::byte> buffer);

  const UdpCounters& counters() const { return counters_; }

 private:
  int fd_ = -1;
  UdpEndpoint local_{};
  UdpCounters counters_{};
};

}  // namespace traverse::drivers::udp
