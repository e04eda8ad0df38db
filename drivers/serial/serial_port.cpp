#include "drivers/serial/serial_port.hpp"

#include <errno.h>
#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>

namespace traverse::drivers::serial {
namespace {

struct BaudEntry {
  std::uint32_t baud;
  speed_t speed;
};

constexpr std::array<BaudEntry, 11> kBaudTable{{
    {4800, B4800},
    {9600, B9600},
    {19200, B19200},
    {38400, B38400},
    {57600, B57600},
    {115200, B115200},
    {230400, B230400},
    {460800, B460800},
    {500000, B500000},
    {576000, B576000},
    {921600, B921600},
}};

// The device is gone, not merely busy: close and reconnect.
bool is_disconnect(int error_number) {
  return error_number == EIO || error_number == ENODEV || error_number == ENXIO ||
         error_number == EBADF || error_number == EPIPE;
}

}  // namespace

const char* to_string(SerialError error) {
  switch (error) {
    case SerialError::kNone:
      return "ok";
    case SerialError::kUnsupportedBaud:
      return "unsupported baud rate (4800..921600)";
    case SerialError::kBadPath:
      return "bad device path";
    case SerialError::kOpenFailed:
      return "cannot open device";
    case SerialError::kNotATty:
      return "not a terminal device";
    case SerialError::kConfigFailed:
      return "cannot configure terminal";
    case SerialError::kNotOpen:
      return "port not open";
  }
  return "unknown";
}

bool baud_to_speed(std::uint32_t baud, unsigned& speed) {
  for (const BaudEntry& e : kBaudTable) {
    if (e.baud == baud) {
      speed = static_cast<unsigned>(e.speed);
      return true;
    }
  }
  return false;
}

SerialPort::~SerialPort() {
  close();
}

SerialError SerialPort::set_path(std::string_view path) {
  if (path.empty() || path.size() > kMaxPathLength)
    return SerialError::kBadPath;
  std::copy(path.begin(), path.end(), path_.begin());
  path_[path.size()] = '\0';
  path_length_ = path.size();
  return SerialError::kNone;
}

SerialError SerialPort::open(std::string_view path, std::uint32_t baud) {
  close();
  configured_ = false;
  if (!baud_to_speed(baud, speed_))
    return SerialError::kUnsupportedBaud;
  if (const SerialError e = set_path(path); e != SerialError::kNone)
    return e;
  configured_ = true;
  backoff_ = kReconnectInitial;
  next_retry_ = 0;
  return open_device();
}

SerialError SerialPort::open_device() {
  const int fd = ::open(path_.data(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    last_errno_ = errno;
    return SerialError::kOpenFailed;
  }
  if (!::isatty(fd)) {
    last_errno_ = ENOTTY;
    ::close(fd);
    return SerialError::kNotATty;
  }
  termios tio{};
  if (::tcgetattr(fd, &tio) != 0) {
    last_errno_ = errno;
    ::close(fd);
    return SerialError::kConfigFailed;
  }
  ::cfmakeraw(&tio);
  tio.c_cflag &= ~static_cast<tcflag_t>(CSTOPB | PARENB | CSIZE | CRTSCTS);
  tio.c_cflag |= CS8 | CLOCAL | CREAD;
  tio.c_iflag &= ~static_cast<tcflag_t>(IXON | IXOFF | IXANY);
  tio.c_cc[VMIN] = 0;
  tio.c_cc[VTIME] = 0;
  if (::cfsetispeed(&tio, static_cast<speed_t>(speed_)) != 0 ||
      ::cfsetospeed(&tio, static_cast<speed_t>(speed_)) != 0 ||
      ::tcsetattr(fd, TCSANOW, &tio) != 0) {
    last_errno_ = errno;
    ::close(fd);
    return SerialError::kConfigFailed;
  }
  // Stale bytes from before we configured the line may be in any mode; drop them.
  ::tcflush(fd, TCIFLUSH);
  fd_ = fd;
  ++counters_.opens;
  backoff_ = kReconnectInitial;
  return SerialError::kNone;
}

void SerialPort::close() {
  if (fd_ >= 0) {
    ::close(fd_);
    fd_ = -1;
  }
}

void SerialPort::disconnect(rcs::Nanos now, int error_number) {
  last_errno_ = error_number;
  ++counters_.disconnects;
  close();
  next_retry_ = now + backoff_;
}

ReadResult SerialPort::read(std::span<std::uint8_t> buffer, rcs::Nanos now) {
  if (fd_ < 0)
    return {ReadStatus::kClosed, 0, 0};
  if (buffer.empty())
    return {ReadStatus::kNone, 0, 0};
  const ssize_t n = ::read(fd_, buffer.data(), buffer.size());
  if (n > 0) {
    counters_.bytes_read += static_cast<std::uint64_t>(n);
    return {ReadStatus::kBytes, static_cast<std::size_t>(n), 0};
  }
  if (n == 0) {
    // With VMIN=0/VTIME=0 a tty returns 0 when idle, and also after a hang-up (USB unplugged):
    // poll(2) tells them apart.
    pollfd p{fd_, POLLIN, 0};
    if (::poll(&p, 1, 0) == 1 && (p.revents & (POLLHUP | POLLERR | POLLNVAL)) != 0) {
      disconnect(now, EIO);
      return {ReadStatus::kClosed, 0, EIO};
    }
    return {ReadStatus::kNone, 0, 0};
  }
  const int e = errno;
  if (e == EAGAIN || e == EWOULDBLOCK || e == EINTR)
    return {ReadStatus::kNone, 0, 0};
  if (is_disconnect(e)) {
    disconnect(now, e);
    return {ReadStatus::kClosed, 0, e};
  }
  ++counters_.read_errors;
  last_errno_ = e;
  return {ReadStatus::kError, 0, e};
}

WriteResult SerialPort::write(std::span<const std::uint8_t> bytes, rcs::Nanos now) {
  if (fd_ < 0)
    return {false, 0, 0};
  const ssize_t n = ::write(fd_, bytes.data(), bytes.size());
  if (n >= 0) {
    counters_.bytes_written += static_cast<std::uint64_t>(n);
    return {true, static_cast<std::size_t>(n), 0};
  }
  const int e = errno;
  if (e == EAGAIN || e == EWOULDBLOCK || e == EINTR)
    return {true, 0, e};
  ++counters_.write_errors;
  if (is_disconnect(e))
    disconnect(now, e);
  return {false, 0, e};
}

bool SerialPort::poll(rcs::Nanos now) {
  if (fd_ >= 0)
    return true;
  if (!configured_ || now < next_retry_)
    return false;
  if (open_device() == SerialError::kNone)
    return true;
  ++counters_.open_failures;
  backoff_ = std::min(backoff_ * 2, kReconnectMax);
  next_retry_ = now + backoff_;
  return false;
}

}  // namespace traverse::drivers::serial
