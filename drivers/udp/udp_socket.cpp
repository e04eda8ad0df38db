#include "drivers/udp/udp_socket.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>
#include <cerrno>

#include <utility>

namespace traverse::drivers::udp {
namespace {

sockaddr_in to_sockaddr(const UdpEndpoint& endpoint) {
  sockaddr_in sa{};
  sa.sin_family = AF_INET;
  sa.sin_port = htons(endpoint.port);
  sa.sin_addr.s_addr = htonl(endpoint.address);
  return sa;
}

}  // namespace

bool parse_endpoint(std::string_view text, UdpEndpoint& out) {
  // The rule lives in rcs so that the channel placement check accepts exactly what opens here.
  rcs::Ipv4Endpoint parsed;
  if (!rcs::parse_ipv4_endpoint(text, parsed))
    return false;
  out = UdpEndpoint{parsed.address, parsed.port};
  return true;
}

std::size_t format_endpoint(const UdpEndpoint& endpoint, std::span<char> out) {
  char text[32];
  std::size_t n = 0;
  auto put_number = [&](std::uint32_t v) {
    char digits[10];
    std::size_t k = 0;
    do {
      digits[k++] = static_cast<char>('0' + v % 10);
      v /= 10;
    } while (v != 0);
    while (k > 0)
      text[n++] = digits[--k];
  };
  for (int shift = 24; shift >= 0; shift -= 8) {
    put_number((endpoint.address >> shift) & 0xFFu);
    text[n++] = shift == 0 ? ':' : '.';
  }
  put_number(endpoint.port);
  if (out.size() < n + 1)
    return 0;
  for (std::size_t i = 0; i < n; ++i)
    out[i] = text[i];
  out[n] = '\0';
  return n;
}

const char* to_string(UdpOpenError error) {
  switch (error) {
    case UdpOpenError::kOk:
      return "ok";
    case UdpOpenError::kBadEndpoint:
      return "bad endpoint (want a.b.c.d:port or localhost:port)";
    case UdpOpenError::kSocket:
      return "socket() failed";
    case UdpOpenError::kOption:
      return "setsockopt() failed";
    case UdpOpenError::kBind:
      return "bind() failed";
  }
  return "?";
}

const char* to_string(UdpStatus status) {
  switch (status) {
    case UdpStatus::kOk:
      return "ok";
    case UdpStatus::kWouldBlock:
      return "would block";
    case UdpStatus::kTruncated:
      return "truncated";
    case UdpStatus::kError:
      return "error";
    case UdpStatus::kNotOpen:
      return "not open";
  }
  return "?";
}

UdpSocket::~UdpSocket() {
  close();
}

UdpSocket::UdpSocket(UdpSocket&& other) noexcept
    : fd_(std::exchange(other.fd_, -1)), local_(other.local_), counters_(other.counters_) {}

UdpSocket& UdpSocket::operator=(UdpSocket&& other) noexcept {
  if (this != &other) {
    close();
    fd_ = std::exchange(other.fd_, -1);
    local_ = other.local_;
    counters_ = other.counters_;
  }
  return *this;
}

void UdpSocket::close() {
  if (fd_ >= 0)
    ::close(fd_);
  fd_ = -1;
}

UdpOpenResult UdpSocket::open(std::string_view local, const UdpSocketOptions& options) {
  UdpEndpoint endpoint;
  if (!parse_endpoint(local, endpoint))
    return UdpOpenResult{UdpOpenError::kBadEndpoint, 0};
  return open(endpoint, options);
}

UdpOpenResult UdpSocket::open(const UdpEndpoint& local, const UdpSocketOptions& options) {
  close();
  counters_ = UdpCounters{};
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd < 0)
    return UdpOpenResult{UdpOpenError::kSocket, errno};
  auto fail = [fd](UdpOpenError error) {
    const int saved = errno;
    ::close(fd);
    return UdpOpenResult{error, saved};
  };
  const int one = 1;
  if (options.reuse_address && ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof(one)) != 0)
    return fail(UdpOpenError::kOption);
  if (options.receive_buffer_bytes > 0 &&
      ::setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &options.receive_buffer_bytes, sizeof(int)) != 0)
    return fail(UdpOpenError::kOption);
  if (options.send_buffer_bytes > 0 &&
      ::setsockopt(fd, SOL_SOCKET, SO_SNDBUF, &options.send_buffer_bytes, sizeof(int)) != 0)
    return fail(UdpOpenError::kOption);
  sockaddr_in sa = to_sockaddr(local);
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&sa), sizeof(sa)) != 0)
    return fail(UdpOpenError::kBind);
  socklen_t length = sizeof(sa);
  if (::getsockname(fd, reinterpret_cast<sockaddr*>(&sa), &length) != 0)
    return fail(UdpOpenError::kBind);
  fd_ = fd;
  local_ = UdpEndpoint{ntohl(sa.sin_addr.s_addr), ntohs(sa.sin_port)};
  return UdpOpenResult{};
}

UdpIoResult UdpSocket::send_to(std::span<const std::byte> datagram, const UdpEndpoint& to) {
  UdpIoResult result;
  result.peer = to;
  if (fd_ < 0) {
    result.status = UdpStatus::kNotOpen;
    return result;
  }
  const sockaddr_in sa = to_sockaddr(to);
  const ssize_t n = ::sendto(fd_, datagram.data(), datagram.size(), MSG_DONTWAIT | MSG_NOSIGNAL,
                             reinterpret_cast<const sockaddr*>(&sa), sizeof(sa));
  if (n < 0) {
    result.errno_value = errno;
    if (result.errno_value == EAGAIN || result.errno_value == EWOULDBLOCK ||
        result.errno_value == ENOBUFS) {
      result.status = UdpStatus::kWouldBlock;
      ++counters_.send_would_block;
    } else {
      result.status = UdpStatus::kError;
      ++counters_.send_errors;
    }
    return result;
  }
  result.bytes = static_cast<std::size_t>(n);
  ++counters_.sent;
  counters_.sent_bytes += result.bytes;
  return result;
}

UdpIoResult UdpSocket::receive(std::span<std::byte> buffer) {
  UdpIoResult result;
  if (fd_ < 0) {
    result.status = UdpStatus::kNotOpen;
    return result;
  }
  sockaddr_in sa{};
  socklen_t length = sizeof(sa);
  // MSG_TRUNC makes Linux return the datagram's real size, so an oversized one is recognised.
  const ssize_t n = ::recvfrom(fd_, buffer.data(), buffer.size(), MSG_DONTWAIT | MSG_TRUNC,
                               reinterpret_cast<sockaddr*>(&sa), &length);
  if (n < 0) {
    result.errno_value = errno;
    if (result.errno_value == EAGAIN || result.errno_value == EWOULDBLOCK) {
      result.status = UdpStatus::kWouldBlock;
    } else {
      // ECONNREFUSED etc. from an earlier send's ICMP reply: reported, the socket stays usable.
      result.status = UdpStatus::kError;
      ++counters_.receive_errors;
    }
    return result;
  }
  result.bytes = static_cast<std::size_t>(n);
  result.peer = UdpEndpoint{ntohl(sa.sin_addr.s_addr), ntohs(sa.sin_port)};
  ++counters_.received;
  counters_.received_bytes += result.bytes;
  if (result.bytes > buffer.size()) {
    result.status = UdpStatus::kTruncated;
    ++counters_.receive_truncated;
  }
  return result;
}

}  // namespace traverse::drivers::udp
