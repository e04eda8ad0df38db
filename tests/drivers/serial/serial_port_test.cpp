// The serial port against a pseudo-terminal pair (DESIGN.md section 5: no hardware on the build
// machines): raw 8N1 at 115200, non-blocking reads, and reconnect with backoff after the peer goes.
#include "drivers/serial/serial_port.hpp"

#include <errno.h>
#include <fcntl.h>
#include <gtest/gtest.h>
#include <stdlib.h>
#include <termios.h>
#include <unistd.h>

#include <array>
#include <string>
#include <vector>

#include "tests/support/alloc_guard.hpp"
#include "tests/support/pty_pair.hpp"

namespace traverse::drivers::serial {
namespace {

// The test is the device: it holds the master side, the driver opens the slave by path. The pty
// keeps the kernel's cooked defaults, so the termios checks below see the driver's own settings.
class Pty : public test::PtyPair {
 public:
  Pty() : PtyPair(Mode::kAsCreated) {}
  void close() { close_master(); }
  const std::string& path() const { return slave_path(); }
  void send(const std::vector<std::uint8_t>& bytes) const {
    ASSERT_EQ(::write(master_fd(), bytes.data(), bytes.size()), static_cast<ssize_t>(bytes.size()));
  }
  std::vector<std::uint8_t> receive() const {
    std::vector<std::uint8_t> out;
    std::array<std::uint8_t, 512> buf{};
    for (int tries = 0; tries < 200; ++tries) {
      const ssize_t n = ::read(master_fd(), buf.data(), buf.size());
      if (n > 0)
        out.insert(out.end(), buf.begin(), buf.begin() + n);
      else if (!out.empty())
        break;
      else
        ::usleep(1000);
    }
    return out;
  }
};

// Reads until `count` bytes arrived or about a second passed (the pty delivers asynchronously).
std::vector<std::uint8_t> read_bytes(SerialPort& port, std::size_t count, rcs::Nanos now = 0) {
  std::vector<std::uint8_t> out;
  std::array<std::uint8_t, 64> buf{};
  for (int tries = 0; tries < 1000 && out.size() < count; ++tries) {
    const ReadResult r = port.read(buf, now);
    if (r.status == ReadStatus::kBytes)
      out.insert(out.end(), buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(r.bytes));
    else if (r.status == ReadStatus::kNone)
      ::usleep(1000);
    else
      break;
  }
  return out;
}

TEST(SerialPort, BaudTable) {
  unsigned speed = 0;
  EXPECT_TRUE(baud_to_speed(4800, speed));
  EXPECT_EQ(speed, static_cast<unsigned>(B4800));
  EXPECT_TRUE(baud_to_speed(115200, speed));
  EXPECT_EQ(speed, static_cast<unsigned>(B115200));
  EXPECT_TRUE(baud_to_speed(921600, speed));
  EXPECT_FALSE(baud_to_speed(1200, speed));
  EXPECT_FALSE(baud_to_speed(115201, speed));
  EXPECT_FALSE(baud_to_speed(1000000, speed));
}

TEST(SerialPort, RefusesBadArguments) {
  Pty pty;
  SerialPort port;
  EXPECT_EQ(port.open(pty.path(), 12345), SerialError::kUnsupportedBaud);
  EXPECT_FALSE(port.is_open());
  EXPECT_EQ(port.open("", 9600), SerialError::kBadPath);
  EXPECT_EQ(port.open(std::string(300, 'x'), 9600), SerialError::kBadPath);
  EXPECT_EQ(port.open("/nonexistent/tty", 9600), SerialError::kOpenFailed);
  EXPECT_EQ(port.last_errno(), ENOENT);
  EXPECT_EQ(port.open("/dev/null", 9600), SerialError::kNotATty);
  EXPECT_STREQ(to_string(SerialError::kUnsupportedBaud), "unsupported baud rate (4800..921600)");
}

TEST(SerialPort, OpensRaw8N1At115200) {
  Pty pty;
  SerialPort port;
  ASSERT_EQ(port.open(pty.path(), 115200), SerialError::kNone);
  EXPECT_TRUE(port.is_open());
  termios tio{};
  ASSERT_EQ(::tcgetattr(port.fd(), &tio), 0);
  EXPECT_EQ(::cfgetispeed(&tio), static_cast<speed_t>(B115200));
  EXPECT_EQ(::cfgetospeed(&tio), static_cast<speed_t>(B115200));
  EXPECT_EQ(tio.c_cflag & CSIZE, static_cast<tcflag_t>(CS8));
  EXPECT_EQ(tio.c_cflag & (PARENB | CSTOPB | CRTSCTS), 0u);
  EXPECT_EQ(tio.c_lflag & (ICANON | ECHO | ISIG), 0u);
  EXPECT_EQ(tio.c_iflag & (IXON | IXOFF | ICRNL), 0u);
  EXPECT_EQ(tio.c_oflag & OPOST, 0u);
  EXPECT_EQ(tio.c_cc[VMIN], 0);
  EXPECT_EQ(tio.c_cc[VTIME], 0);
  EXPECT_NE(::fcntl(port.fd(), F_GETFL) & O_NONBLOCK, 0);
}

TEST(SerialPort, PassesEveryByteValueUnchanged) {
  Pty pty;
  SerialPort port;
  ASSERT_EQ(port.open(pty.path(), 115200), SerialError::kNone);
  std::array<std::uint8_t, 8> buf{};
  EXPECT_EQ(port.read(buf, 0).status, ReadStatus::kNone);  // idle: nothing, no block
  std::vector<std::uint8_t> all(256);
  for (int i = 0; i < 256; ++i)
    all[static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(i);
  pty.send(all);  // includes CR, ^C, XON/XOFF, ^D, DEL: raw mode must not touch them
  EXPECT_EQ(read_bytes(port, all.size()), all);
  EXPECT_EQ(port.counters().bytes_read, 256u);

  const std::vector<std::uint8_t> out{'$', 'A', '\n', 0x11, 0x00, 0xff};
  const WriteResult w = port.write(out, 0);
  EXPECT_TRUE(w.ok);
  EXPECT_EQ(w.bytes, out.size());
  EXPECT_EQ(pty.receive(), out);  // no "\n" -> "\r\n"
}

TEST(SerialPort, ReadsWithoutAllocating) {
  Pty pty;
  SerialPort port;
  ASSERT_EQ(port.open(pty.path(), 115200), SerialError::kNone);
  const std::vector<std::uint8_t> line{'$', 'G', 'P', '\r', '\n'};
  std::array<std::uint8_t, 64> buf{};
  std::size_t got = 0;
  const auto allocations = test::allocations_in_steady_state(5, 50, [&] {
    pty.send(line);
    for (int tries = 0; tries < 1000; ++tries) {
      const ReadResult r = port.read(buf, 0);
      if (r.status == ReadStatus::kBytes) {
        got += r.bytes;
        break;
      }
      ::usleep(100);
    }
    port.write(std::span<const std::uint8_t>(line.data(), line.size()), 0);
    port.poll(0);
  });
  EXPECT_EQ(allocations, 0u);
  EXPECT_GE(got, 55u);
}

TEST(SerialPort, ReconnectsWithBackoffAfterThePeerCloses) {
  SerialPort port;
  auto first = std::make_unique<Pty>();
  ASSERT_EQ(port.open(first->path(), 115200), SerialError::kNone);
  first->send({'a', 'b'});
  EXPECT_EQ(read_bytes(port, 2), (std::vector<std::uint8_t>{'a', 'b'}));

  // The device goes away: the pty slave reports EIO, the port closes itself.
  const rcs::Nanos t0 = 10 * rcs::kNanosPerSecond;
  first->close();
  std::array<std::uint8_t, 16> buf{};
  const ReadResult gone = port.read(buf, t0);
  EXPECT_EQ(gone.status, ReadStatus::kClosed);
  EXPECT_EQ(gone.error_number, EIO);
  EXPECT_FALSE(port.is_open());
  EXPECT_EQ(port.counters().disconnects, 1u);
  EXPECT_EQ(port.next_retry(), t0 + kReconnectInitial);
  EXPECT_EQ(port.read(buf, t0).status, ReadStatus::kClosed);
  EXPECT_FALSE(port.write(std::vector<std::uint8_t>{'x'}, t0).ok);

  // Not yet due: no attempt. Due: the old path is gone, so the attempt fails and backoff doubles.
  EXPECT_FALSE(port.poll(t0 + kReconnectInitial - 1));
  EXPECT_EQ(port.counters().open_failures, 0u);
  const std::string old_path = first->path();
  first.reset();
  rcs::Nanos now = t0 + kReconnectInitial;
  EXPECT_FALSE(port.poll(now));
  EXPECT_EQ(port.counters().open_failures, 1u);
  EXPECT_EQ(port.backoff(), 2 * kReconnectInitial);
  EXPECT_EQ(port.next_retry(), now + 2 * kReconnectInitial);
  // Backoff keeps doubling up to its cap.
  for (int i = 0; i < 10; ++i) {
    now = port.next_retry();
    EXPECT_FALSE(port.poll(now));
  }
  EXPECT_EQ(port.backoff(), kReconnectMax);
  EXPECT_EQ(port.next_retry(), now + kReconnectMax);

  // The device comes back (here as a new pty, maybe under a new name): the port follows it.
  Pty second;
  ASSERT_EQ(port.set_path(second.path()), SerialError::kNone);
  EXPECT_FALSE(port.poll(port.next_retry() - 1));
  ASSERT_TRUE(port.poll(port.next_retry()));
  EXPECT_EQ(port.backoff(), kReconnectInitial);
  EXPECT_EQ(port.counters().opens, 2u);
  second.send({'c', 'd', 'e'});
  EXPECT_EQ(read_bytes(port, 3), (std::vector<std::uint8_t>{'c', 'd', 'e'}));
  termios tio{};
  ASSERT_EQ(::tcgetattr(port.fd(), &tio), 0);
  EXPECT_EQ(::cfgetispeed(&tio), static_cast<speed_t>(B115200));
  (void)old_path;
}

}  // namespace
}  // namespace traverse::drivers::serial
