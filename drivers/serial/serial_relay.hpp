// Keeps a serial device (the GPS, the IMU) open on a thread of its own and relays its bytes into
// a local stream socket that the POSE node reads (DESIGN.md sections 3 and 5: no device waits on
// a cycle). A device that vanishes and comes back (a USB adapter re-plugged, traverse-sim
// restarted behind its fixed link) is reopened with SerialPort's backoff outside every cycle, and
// the node's descriptor never changes, so no cycle ever closes or swaps one. The loop allocates
// nothing after start().
#pragma once

#include <pthread.h>

#include <array>
#include <atomic>
#include <cstdint>
#include <string>
#include <string_view>

#include "drivers/serial/serial_port.hpp"

namespace traverse::drivers::serial {

class SerialRelay {
 public:
  SerialRelay() = default;
  ~SerialRelay();  // stop()
  SerialRelay(const SerialRelay&) = delete;
  SerialRelay& operator=(const SerialRelay&) = delete;

  // Start-up: opens the device (it must be there: `error` names `what`, the path and the reason)
  // and starts the thread. `what` ("gps") names the thread and the messages.
  bool start(const char* what, std::string_view path, std::uint32_t baud, std::string& error);
  // The node's end (non-blocking, a byte stream like the tty): handed over once, owned by the
  // taker from then on; -1 after the first call.
  int take_node_fd();
  void stop();

  // Any thread, race-free.
  bool connected() const { return connected_.load(std::memory_order_acquire); }
  std::uint64_t disconnects() const { return disconnects_.load(std::memory_order_relaxed); }
  std::uint64_t reopens() const { return reopens_.load(std::memory_order_relaxed); }
  std::uint64_t bytes() const { return bytes_.load(std::memory_order_relaxed); }
  // Bytes the node did not take in time (its socket buffer full): counted, never silent.
  std::uint64_t dropped_bytes() const { return dropped_.load(std::memory_order_relaxed); }
  const char* what() const { return what_.data(); }
  std::string_view path() const { return port_.path(); }

 private:
  static void* thread_entry(void* self);
  void loop();

  SerialPort port_;  // the relay thread's alone once started
  std::array<char, 16> what_{};
  int relay_fd_ = -1;
  int node_fd_ = -1;
  pthread_t thread_{};
  bool running_ = false;
  std::atomic<bool> stop_{false};
  std::atomic<bool> connected_{false};
  std::atomic<std::uint64_t> disconnects_{0};
  std::atomic<std::uint64_t> reopens_{0};
  std::atomic<std::uint64_t> bytes_{0};
  std::atomic<std::uint64_t> dropped_{0};
};

}  // namespace traverse::drivers::serial
