#include "drivers/serial/serial_relay.hpp"

#include <fcntl.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <ctime>

#include "firmware_like/rcs/clock.hpp"
#include "firmware_like/rcs/thread_start.hpp"

namespace traverse::drivers::serial {
namespace {

constexpr int kPollMillis = 50;  // how soon stop() is seen, and the retry tick while closed

}  // namespace

SerialRelay::~SerialRelay() {
  stop();
}

bool SerialRelay::start(const char* what, std::string_view path, std::uint32_t baud,
                        std::string& error) {
  std::strncpy(what_.data(), what, what_.size() - 1);
  const SerialError opened = port_.open(path, baud);
  if (opened != SerialError::kNone) {
    error = std::string(what) + ": " + std::string(path) + ": " + to_string(opened);
    if (port_.last_errno() != 0)
      error += std::string(" (") + std::strerror(port_.last_errno()) + ")";
    return false;
  }
  int pair[2] = {-1, -1};
  if (::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, pair) != 0) {
    error = std::string(what) + ": cannot create the relay socket: " + std::strerror(errno);
    return false;
  }
  relay_fd_ = pair[0];
  node_fd_ = pair[1];
  ::fcntl(relay_fd_, F_SETFL, ::fcntl(relay_fd_, F_GETFL) | O_NONBLOCK);
  ::fcntl(node_fd_, F_SETFL, ::fcntl(node_fd_, F_GETFL) | O_NONBLOCK);
  connected_.store(true, std::memory_order_release);
  stop_.store(false, std::memory_order_release);
  const int rc = rcs::start_thread_and_wait(thread_, nullptr, &SerialRelay::thread_entry, this);
  if (rc != 0) {
    error = std::string(what) + ": cannot start the relay thread: " + std::strerror(rc);
    return false;
  }
  ::pthread_setname_np(thread_, what_.data());
  running_ = true;
  return true;
}

int SerialRelay::take_node_fd() {
  const int fd = node_fd_;
  node_fd_ = -1;
  return fd;
}

void SerialRelay::stop() {
  if (running_) {
    stop_.store(true, std::memory_order_release);
    ::pthread_join(thread_, nullptr);
    running_ = false;
  }
  if (relay_fd_ >= 0)
    ::close(relay_fd_);
  relay_fd_ = -1;
  if (node_fd_ >= 0)
    ::close(node_fd_);
  node_fd_ = -1;
  port_.close();
}

void* SerialRelay::thread_entry(void* self) {
  rcs::mark_helper_thread();
  static_cast<SerialRelay*>(self)->loop();
  return nullptr;
}

void SerialRelay::loop() {
  std::array<std::uint8_t, 4096> buffer{};
  while (!stop_.load(std::memory_order_acquire)) {
    const rcs::Nanos now = rcs::steady_now();
    if (!port_.is_open()) {
      if (port_.poll(now)) {
        reopens_.fetch_add(1, std::memory_order_relaxed);
        connected_.store(true, std::memory_order_release);
      } else {
        ::poll(nullptr, 0, kPollMillis);
      }
      continue;
    }
    pollfd p{port_.fd(), POLLIN, 0};
    if (::poll(&p, 1, kPollMillis) <= 0 && (p.revents == 0))
      continue;
    const ReadResult r = port_.read(buffer, now);
    if (r.status == ReadStatus::kClosed) {
      connected_.store(false, std::memory_order_release);
      disconnects_.fetch_add(1, std::memory_order_relaxed);
      continue;
    }
    if (r.status != ReadStatus::kBytes)
      continue;
    bytes_.fetch_add(r.bytes, std::memory_order_relaxed);
    const ssize_t sent = ::send(relay_fd_, buffer.data(), r.bytes, MSG_DONTWAIT | MSG_NOSIGNAL);
    const std::size_t taken = sent > 0 ? static_cast<std::size_t>(sent) : 0;
    if (taken < r.bytes)
      dropped_.fetch_add(r.bytes - taken, std::memory_order_relaxed);
  }
}

}  // namespace traverse::drivers::serial
