#include "firmware_like/rcs/sd_notify.hpp"

#include <unistd.h>

#include <cstddef>
#include <cstdlib>
#include <cstring>

namespace traverse::rcs {

SdNotifier::~SdNotifier() {
  if (fd_ >= 0)
    ::close(fd_);
}

bool SdNotifier::open(const char** why) {
  const char* path = std::getenv("NOTIFY_SOCKET");
  if (path == nullptr || path[0] == '\0')
    return true;
  const std::size_t length = std::strlen(path);
  if ((path[0] != '/' && path[0] != '@') || length >= sizeof address_.sun_path) {
    if (why != nullptr)
      *why = "NOTIFY_SOCKET is neither an absolute path nor an @abstract name that fits";
    return false;
  }
  address_.sun_family = AF_UNIX;
  std::memcpy(address_.sun_path, path, length);
  if (path[0] == '@')
    address_.sun_path[0] = '\0';  // Linux's abstract namespace
  address_length_ = static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + length);
  fd_ = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
  if (fd_ < 0) {
    if (why != nullptr)
      *why = "cannot create the notification socket";
    return false;
  }
  if (const char* usec = std::getenv("WATCHDOG_USEC"); usec != nullptr) {
    // WATCHDOG_PID, when set, names the process meant; another's watchdog is not ours.
    const char* pid = std::getenv("WATCHDOG_PID");
    if (pid == nullptr || std::strtol(pid, nullptr, 10) == ::getpid())
      watchdog_ = static_cast<Nanos>(std::strtoll(usec, nullptr, 10)) * 1000;
  }
  return true;
}

bool SdNotifier::notify(const char* state) const {
  if (fd_ < 0)
    return false;
  return ::sendto(fd_, state, std::strlen(state), MSG_NOSIGNAL,
                  reinterpret_cast<const sockaddr*>(&address_), address_length_) >= 0;
}

}  // namespace traverse::rcs
