// A pseudo-terminal pair for serial tests (DESIGN.md section 5: no serial hardware on the build
// machines). The test or mock peer holds the master, non-blocking; the code under test opens the
// slave by path, exactly as it would open /dev/ttyUSB0.
#pragma once

#include <fcntl.h>
#include <gtest/gtest.h>
#include <stdlib.h>
#include <termios.h>
#include <unistd.h>

#include <array>
#include <string>

namespace traverse::test {

class PtyPair {
 public:
  // kRaw (the default) puts the line in raw mode from the start, so nothing the peer writes before
  // the driver configures the port is echoed or mangled. kAsCreated keeps the kernel's cooked
  // defaults, for tests that check the driver's own termios set-up.
  enum class Mode { kRaw, kAsCreated };

  explicit PtyPair(Mode mode = Mode::kRaw) {
    master_ = ::posix_openpt(O_RDWR | O_NOCTTY | O_NONBLOCK);
    EXPECT_GE(master_, 0);
    if (master_ < 0)
      return;
    EXPECT_EQ(::grantpt(master_), 0);
    EXPECT_EQ(::unlockpt(master_), 0);
    std::array<char, 128> name{};
    EXPECT_EQ(::ptsname_r(master_, name.data(), name.size()), 0);
    slave_path_ = name.data();
    if (mode == Mode::kRaw) {
      // Termios requests on the master act on the slave's settings (one line discipline).
      termios tio{};
      EXPECT_EQ(::tcgetattr(master_, &tio), 0);
      ::cfmakeraw(&tio);
      EXPECT_EQ(::tcsetattr(master_, TCSANOW, &tio), 0);
    }
  }
  ~PtyPair() { close_master(); }
  PtyPair(const PtyPair&) = delete;
  PtyPair& operator=(const PtyPair&) = delete;

  // The peer hangs up: the slave side then reads EIO, like a pulled USB adapter.
  void close_master() {
    if (master_ >= 0)
      ::close(master_);
    master_ = -1;
  }

  bool ok() const { return master_ >= 0 && !slave_path_.empty(); }
  int master_fd() const { return master_; }
  const std::string& slave_path() const { return slave_path_; }

 private:
  int master_ = -1;
  std::string slave_path_;
};

}  // namespace traverse::test
