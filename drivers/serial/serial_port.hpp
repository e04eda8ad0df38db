// A termios serial port for the GPS and IMU (DESIGN.md section 5): raw 8N1, non-blocking reads
// into the caller's buffer, and reconnect with exponential backoff when the device goes away.
// Time comes from the caller (DESIGN.md section 3: lockstep runs replay bit for bit); nothing here
// allocates or throws after open(). See docs/serial-nmea.md.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

#include "firmware_like/rcs/time.hpp"

namespace traverse::drivers::serial {

constexpr std::size_t kMaxPathLength = 255;
constexpr rcs::Nanos kReconnectInitial = 100 * rcs::kNanosPerMilli;
constexpr rcs::Nanos kReconnectMax = 5 * rcs::kNanosPerSecond;

enum class SerialError : std::uint8_t {
  kNone,
  kUnsupportedBaud,  // not in the table (4800..921600)
  kBadPath,          // empty or longer than kMaxPathLength
  kOpenFailed,       // open(2) failed; errno in last_errno()
  kNotATty,
  kConfigFailed,  // tcgetattr/tcsetattr/cfset*speed failed
  kNotOpen,
};
const char* to_string(SerialError error);

enum class ReadStatus : std::uint8_t {
  kBytes,   // `bytes` bytes were read
  kNone,    // nothing waiting
  kClosed,  // the device went away: the port closed itself and will reopen from poll()
  kError,   // a read error that leaves the port open (counted)
};

struct ReadResult {
  ReadStatus status = ReadStatus::kNone;
  std::size_t bytes = 0;
  int error_number = 0;
};

struct WriteResult {
  bool ok = false;        // false: not open, or the device went away (then the port closed itself)
  std::size_t bytes = 0;  // may be short: the kernel buffer is full
  int error_number = 0;
};

struct SerialCounters {
  std::uint64_t bytes_read = 0;
  std::uint64_t bytes_written = 0;
  std::uint64_t opens = 0;          // successful opens, including reopens
  std::uint64_t open_failures = 0;  // failed reopen attempts
  std::uint64_t disconnects = 0;
  std::uint64_t read_errors = 0;
  std::uint64_t write_errors = 0;
};

// True and the termios speed constant when `baud` is supported.
bool baud_to_speed(std::uint32_t baud, unsigned& speed);

class SerialPort {
 public:
  SerialPort() = default;
  ~SerialPort();
  SerialPort(const SerialPort&) = delete;
  SerialPort& operator=(const SerialPort&) = delete;

  // Start-up: remembers path and baud and opens the device. On failure the port stays closed;
  // poll() keeps trying for errors that a device can recover from (kOpenFailed).
  SerialError open(std::string_view path, std::uint32_t baud);
  void close();
  bool is_open() const { return fd_ >= 0; }

  // Points later reopens at another device, e.g. a USB adapter that re-enumerated under a new
  // name (in the field a udev symlink such as /dev/gps keeps one path). Takes effect at the next
  // reopen; an open port is not disturbed.
  SerialError set_path(std::string_view path);

  ReadResult read(std::span<std::uint8_t> buffer, rcs::Nanos now);
  WriteResult write(std::span<const std::uint8_t> bytes, rcs::Nanos now);

  // Reopens a closed port once its retry time has come; backoff doubles on every failure up to
  // kReconnectMax and resets on success. Returns is_open().
  bool poll(rcs::Nanos now);

  rcs::Nanos next_retry() const { return next_retry_; }
  rcs::Nanos backoff() const { return backoff_; }
  int last_errno() const { return last_errno_; }
  const SerialCounters& counters() const { return counters_; }
  int fd() const { return fd_; }  // for the executive's poll(2) on readiness
  std::string_view path() const { return {path_.data(), path_length_}; }

 private:
  SerialError open_device();
  void disconnect(rcs::Nanos now, int error_number);

  std::array<char, kMaxPathLength + 1> path_{};
  std::size_t path_length_ = 0;
  unsigned speed_ = 0;
  bool configured_ = false;  // open() succeeded in validating path and baud
  int fd_ = -1;
  int last_errno_ = 0;
  rcs::Nanos backoff_ = kReconnectInitial;
  rcs::Nanos next_retry_ = 0;
  SerialCounters counters_{};
};

}  // namespace traverse::drivers::serial
