// Test helper: the far end of a socketpair(AF_UNIX, SOCK_SEQPACKET) that stands in for a raw CAN
// socket (DESIGN.md section 5: no vcan on the build machines), sending and receiving
// struct can_frame exactly as the kernel would.
#pragma once

#include <errno.h>
#include <fcntl.h>
#include <gtest/gtest.h>
#include <linux/can.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdint>
#include <cstring>
#include <initializer_list>

namespace traverse::drivers::can::test {

struct SocketPair {
  int ours = -1;  // handed to CanSocket::adopt (which then owns it)
  int peer = -1;
};

inline SocketPair make_socket_pair() {
  int fds[2] = {-1, -1};
  EXPECT_EQ(::socketpair(AF_UNIX, SOCK_SEQPACKET | SOCK_CLOEXEC, 0, fds), 0) << errno;
  ::fcntl(fds[1], F_SETFL, ::fcntl(fds[1], F_GETFL, 0) | O_NONBLOCK);
  return {fds[0], fds[1]};
}

inline ::can_frame raw_frame(std::uint32_t can_id, std::initializer_list<std::uint8_t> data) {
  ::can_frame cf{};
  cf.can_id = can_id;
  for (std::uint8_t b : data)
    cf.data[cf.len++] = b;
  return cf;
}

inline bool peer_send(int peer, const ::can_frame& cf) {
  return ::send(peer, &cf, sizeof cf, MSG_DONTWAIT | MSG_NOSIGNAL) ==
         static_cast<ssize_t>(sizeof cf);
}

// False when nothing is waiting.
inline bool peer_receive(int peer, ::can_frame& cf) {
  return ::recv(peer, &cf, sizeof cf, MSG_DONTWAIT) == static_cast<ssize_t>(sizeof cf);
}

}  // namespace traverse::drivers::can::test
