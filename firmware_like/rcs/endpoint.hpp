// The one rule for a UDP endpoint's text, shared by the channel placement check (channel_config)
// and the UDP driver that opens it (drivers/udp), so the config never accepts what the driver
// cannot open (DESIGN.md section 4: "A UDP bridge carries a channel to another board"). Numeric
// IPv4 or "localhost" only, no DNS: a robot must not stall at start-up on a name server. Pure,
// constexpr and allocation-free; rcs depends on nothing of ours, so the driver includes this.
#pragma once

#include <cstdint>
#include <string_view>

namespace traverse::rcs {

// An IPv4 address and port, both in host byte order.
struct Ipv4Endpoint {
  std::uint32_t address = 0;
  std::uint16_t port = 0;
  bool operator==(const Ipv4Endpoint&) const = default;
};

constexpr std::uint32_t kLoopbackAddress = 0x7F000001u;  // 127.0.0.1

namespace endpoint_detail {

// Decimal 0..max, no sign, no leading zeros beyond a lone "0".
constexpr bool parse_decimal(std::string_view text, std::uint32_t max, std::uint32_t& out) {
  if (text.empty() || text.size() > 5 || (text.size() > 1 && text[0] == '0'))
    return false;
  std::uint32_t value = 0;
  for (const char c : text) {
    if (c < '0' || c > '9')
      return false;
    value = value * 10 + static_cast<std::uint32_t>(c - '0');
  }
  if (value > max)
    return false;
  out = value;
  return true;
}

constexpr bool parse_ipv4(std::string_view text, std::uint32_t& out) {
  std::uint32_t address = 0;
  for (int part = 0; part < 4; ++part) {
    const std::size_t dot = text.find('.');
    const bool last = part == 3;
    if (last != (dot == std::string_view::npos))
      return false;
    std::uint32_t octet = 0;
    if (!parse_decimal(last ? text : text.substr(0, dot), 255, octet))
      return false;
    address = (address << 8) | octet;
    if (!last)
      text.remove_prefix(dot + 1);
  }
  out = address;
  return true;
}

}  // namespace endpoint_detail

// Parses "a.b.c.d:port" or "localhost:port", port 0..65535 (0 asks the system for an ephemeral
// port when binding). `out` is written only on success.
constexpr bool parse_ipv4_endpoint(std::string_view text, Ipv4Endpoint& out) {
  const std::size_t colon = text.rfind(':');
  if (colon == std::string_view::npos)
    return false;
  const std::string_view host = text.substr(0, colon);
  std::uint32_t port = 0;
  if (!endpoint_detail::parse_decimal(text.substr(colon + 1), 65535, port))
    return false;
  std::uint32_t address = 0;
  if (host == "localhost")
    address = kLoopbackAddress;
  else if (!endpoint_detail::parse_ipv4(host, address))
    return false;
  out = Ipv4Endpoint{address, static_cast<std::uint16_t>(port)};
  return true;
}

// What a channel placement may name as a udp endpoint: what the driver parses, and a real port
// (1..65535), because a peer cannot be reached at port 0.
constexpr bool valid_udp_peer_endpoint(std::string_view text) {
  Ipv4Endpoint endpoint;
  return parse_ipv4_endpoint(text, endpoint) && endpoint.port != 0;
}

}  // namespace traverse::rcs
