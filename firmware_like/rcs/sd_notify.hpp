// The service manager's notification protocol (sd_notify(3)), written out because it is one
// datagram and libsystemd is not on the boards' sysroots: READY=1 once the executive runs,
// WATCHDOG=1 while every rate group keeps cycling, STOPPING=1 on the way out, STATUS=... for
// `systemctl status`. Without $NOTIFY_SOCKET (not started by systemd) every call does nothing.
// Non-blocking: a full socket drops the message (systemd then restarts a silent service, which is
// the point of the watchdog). DESIGN.md section 3; docs/vehicle.md.
#pragma once

#include <sys/socket.h>
#include <sys/un.h>

#include <cstdint>

#include "firmware_like/rcs/time.hpp"

namespace traverse::rcs {

class SdNotifier {
 public:
  SdNotifier() = default;
  ~SdNotifier();
  SdNotifier(const SdNotifier&) = delete;
  SdNotifier& operator=(const SdNotifier&) = delete;

  // Start-up: reads $NOTIFY_SOCKET ("/path" or "@abstract") and $WATCHDOG_USEC. False only when
  // the variable is set but unusable (then `why` says so); true without it (nothing to notify).
  bool open(const char** why);
  bool active() const { return fd_ >= 0; }
  // The interval systemd expects pings at (WatchdogSec); 0 when it does not watch.
  Nanos watchdog_interval() const { return watchdog_; }
  // Sends `state` ("READY=1", "WATCHDOG=1", "STATUS=driving"...). False when not sent.
  bool notify(const char* state) const;

 private:
  int fd_ = -1;
  sockaddr_un address_{};
  socklen_t address_length_ = 0;
  Nanos watchdog_ = 0;
};

}  // namespace traverse::rcs
