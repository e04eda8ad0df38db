// CanSocket: non-blocking SocketCAN raw socket with filters, error frames and reopen with backoff
// (DESIGN.md section 5). Nothing here allocates after open(); errors are values.
#include "drivers/can/can_socket.hpp"

#include <errno.h>
#include <fcntl.h>
#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cstring>

namespace traverse::drivers::can {

static_assert(kErrorClassController == CAN_ERR_CRTL && kErrorClassBusOff == CAN_ERR_BUSOFF &&
              kErrorClassRestarted == CAN_ERR_RESTARTED);

namespace {

// The interface is gone or the descriptor is dead: only a new descriptor helps. EPIPE and end of
// stream are how a socketpair peer going away shows; a CAN socket reports ENETDOWN/ENODEV.
bool is_interface_lost(int error) {
  return error == ENETDOWN || error == ENODEV || error == EBADF || error == EPIPE ||
         error == ECONNRESET || error == ENXIO;
}

bool is_can_socket(int fd) {
  sockaddr_storage address{};
  socklen_t length = sizeof address;
  if (::getsockname(fd, reinterpret_cast<sockaddr*>(&address), &length) != 0)
    return false;
  return address.ss_family == AF_CAN;
}

// One kernel filter entry as net/can/af_can.c normalises it at registration and tests it on
// receive (find_rcv_list / can_rcv_filter).
bool kernel_filter_matches(const CanFilter& filter, const CanFrame& frame) {
  std::uint32_t can_id = filter.id;
  std::uint32_t mask = filter.mask;
  const bool inverted = (can_id & CAN_INV_FILTER) != 0;
  if ((mask & CAN_ERR_FLAG) != 0)  // an error-class filter: matches error frames only
    return frame.error && (raw_can_id(frame) & (mask & CAN_ERR_MASK)) != 0;
  if (frame.error)
    return false;
  if ((mask & CAN_EFF_FLAG) != 0 && (can_id & CAN_EFF_FLAG) == 0)
    mask &= (CAN_SFF_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG);
  can_id &= mask;
  const std::uint32_t id = raw_can_id(frame);
  if (inverted)
    return (id & mask) != can_id;
  return (id & mask) == can_id;
}

}  // namespace

bool filter_accepts(std::span<const CanFilter> filters, std::uint32_t error_mask,
                    const CanFrame& frame) {
  if (frame.error && (frame.id & error_mask & CAN_ERR_MASK) != 0)
    return true;
  // Several matching filters still deliver one copy (raw.c drops duplicates of one skb).
  return std::any_of(filters.begin(), filters.end(),
                     [&](const CanFilter& f) { return kernel_filter_matches(f, frame); });
}

ErrorFrameInfo decode_error_frame(const CanFrame& frame) {
  ErrorFrameInfo info;
  if (!frame.error)
    return info;
  const std::uint32_t cls = frame.id;
  const auto& d = frame.data;
  info.tx_timeout = (cls & CAN_ERR_TX_TIMEOUT) != 0;
  info.lost_arbitration = (cls & CAN_ERR_LOSTARB) != 0;
  info.controller = (cls & CAN_ERR_CRTL) != 0;
  info.protocol = (cls & CAN_ERR_PROT) != 0;
  info.transceiver = (cls & CAN_ERR_TRX) != 0;
  info.no_ack = (cls & CAN_ERR_ACK) != 0;
  info.bus_off = (cls & CAN_ERR_BUSOFF) != 0;
  info.bus_error = (cls & CAN_ERR_BUSERROR) != 0;
  info.restarted = (cls & CAN_ERR_RESTARTED) != 0;
  if (info.controller) {
    const std::uint8_t c = d[1];
    info.rx_overflow = (c & CAN_ERR_CRTL_RX_OVERFLOW) != 0;
    info.tx_overflow = (c & CAN_ERR_CRTL_TX_OVERFLOW) != 0;
    // The worst state reported wins.
    if ((c & (CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE)) != 0) {
      info.state = BusState::kPassive;
      info.state_changed = true;
    } else if ((c & (CAN_ERR_CRTL_RX_WARNING | CAN_ERR_CRTL_TX_WARNING)) != 0) {
      info.state = BusState::kWarning;
      info.state_changed = true;
    } else if ((c & CAN_ERR_CRTL_ACTIVE) != 0) {
      info.state = BusState::kActive;
      info.state_changed = true;
    }
  }
  if ((cls & CAN_ERR_CNT) != 0) {
    info.has_counters = true;
    info.tx_error_count = d[6];
    info.rx_error_count = d[7];
  }
  if (info.restarted) {
    info.state = BusState::kActive;
    info.state_changed = true;
  }
  if (info.bus_off) {
    info.state = BusState::kBusOff;
    info.state_changed = true;
  }
  return info;
}

int open_can_raw(std::string_view interface) {
  if (interface.empty())
    return -EINVAL;
  if (interface.size() >= IFNAMSIZ)
    return -ENAMETOOLONG;
  const int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0)
    return -errno;
  ifreq request{};
  std::memcpy(request.ifr_name, interface.data(), interface.size());
  if (::ioctl(fd, SIOCGIFINDEX, &request) != 0) {
    const int error = errno;
    ::close(fd);
    return -error;
  }
  sockaddr_can address{};
  address.can_family = AF_CAN;
  address.can_ifindex = request.ifr_ifindex;
  if (::bind(fd, reinterpret_cast<sockaddr*>(&address), sizeof address) != 0) {
    const int error = errno;
    ::close(fd);
    return -error;
  }
  return fd;
}

CanSocket::~CanSocket() {
  if (fd_ >= 0)
    ::close(fd_);
}

int CanSocket::default_reopen(void* self) {
  const auto* socket = static_cast<const CanSocket*>(self);
  const char* name = socket->interface_.data();
  return open_can_raw(std::string_view(name, ::strnlen(name, kMaxInterfaceName)));
}

int CanSocket::open(std::string_view interface) {
  close(CloseReason::kByCaller);
  interface_.fill('\0');
  if (interface.size() < kMaxInterfaceName)
    std::copy(interface.begin(), interface.end(), interface_.begin());
  const int fd = open_can_raw(interface);
  if (fd < 0) {
    last_errno_ = -fd;
    return -fd;
  }
  fd_ = fd;
  return configure_fd();
}

int CanSocket::adopt(int fd) {
  if (fd < 0)
    return EBADF;
  if (fd_ >= 0 && fd_ != fd)
    ::close(fd_);
  fd_ = fd;
  return configure_fd();
}

void CanSocket::set_reopen_hook(ReopenHook hook, void* context) {
  reopen_hook_ = hook != nullptr ? hook : &CanSocket::default_reopen;
  reopen_context_ = hook != nullptr ? context : this;
}

int CanSocket::configure_fd() {
  const int flags = ::fcntl(fd_, F_GETFL, 0);
  if (flags < 0 || ::fcntl(fd_, F_SETFL, flags | O_NONBLOCK) != 0) {
    last_errno_ = errno;
    return last_errno_;
  }
  kernel_filtering_ = is_can_socket(fd_);
  close_reason_ = CloseReason::kNone;
  reopen_scheduled_ = false;
  bus_state_ = BusState::kActive;
  if (kernel_filtering_ && !apply_kernel_filters())
    return last_errno_;
  return 0;
}

bool CanSocket::apply_kernel_filters() {
  if (!kernel_filtering_ || fd_ < 0)
    return true;
  std::array<can_filter, kMaxFilters> raw{};
  std::size_t n = 0;
  if (!filters_set_) {
    raw[0] = can_filter{0, 0};  // the kernel's default: pass everything
    n = 1;
  } else {
    for (const CanFilter& f : filters_)
      raw[n++] = can_filter{f.id, f.mask};
  }
  const auto length = static_cast<socklen_t>(n * sizeof(can_filter));
  if (::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_FILTER, n > 0 ? raw.data() : nullptr, length) != 0) {
    last_errno_ = errno;
    return false;
  }
  can_err_mask_t mask = error_mask_;
  if (::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &mask, sizeof mask) != 0) {
    last_errno_ = errno;
    return false;
  }
  return true;
}

bool CanSocket::set_filters(std::span<const CanFilter> filters) {
  if (filters.size() > kMaxFilters)
    return false;
  const auto saved = filters_;
  const bool saved_set = filters_set_;
  filters_.clear();
  for (const CanFilter& f : filters)
    filters_.push_back(f);
  filters_set_ = true;
  if (!apply_kernel_filters()) {
    filters_ = saved;
    filters_set_ = saved_set;
    return false;
  }
  return true;
}

void CanSocket::clear_filters() {
  filters_.clear();
  filters_set_ = false;
  apply_kernel_filters();
}

bool CanSocket::enable_error_frames(std::uint32_t error_mask) {
  const std::uint32_t saved = error_mask_;
  error_mask_ = error_mask & CAN_ERR_MASK;
  if (!apply_kernel_filters()) {
    error_mask_ = saved;
    return false;
  }
  return true;
}

void CanSocket::close(CloseReason reason) {
  if (fd_ >= 0)
    ::close(fd_);
  fd_ = -1;
  close_reason_ = reason;
  reopen_scheduled_ = false;
}

void CanSocket::lose_interface(int error) {
  last_errno_ = error;
  ++counters_.interface_lost;
  close(CloseReason::kInterfaceLost);
}

void CanSocket::handle_error_frame(const CanFrame& frame) {
  const ErrorFrameInfo info = decode_error_frame(frame);
  last_error_frame_ = info;
  ++counters_.error_frames;
  counters_.tx_timeout += info.tx_timeout ? 1U : 0U;
  counters_.lost_arbitration += info.lost_arbitration ? 1U : 0U;
  counters_.protocol_errors += (info.protocol || info.bus_error) ? 1U : 0U;
  counters_.no_ack += info.no_ack ? 1U : 0U;
  counters_.controller_overflow += (info.rx_overflow || info.tx_overflow) ? 1U : 0U;
  counters_.restarted += info.restarted ? 1U : 0U;
  if (info.state_changed) {
    if (info.state == BusState::kPassive && bus_state_ != BusState::kPassive)
      ++counters_.error_passive;
    if (info.state == BusState::kWarning && bus_state_ != BusState::kWarning)
      ++counters_.error_warning;
    bus_state_ = info.state;
  }
  if (info.bus_off) {
    ++counters_.bus_off;
    if (can_reopen())
      close(CloseReason::kBusOff);
    bus_state_ = BusState::kBusOff;
  }
}

bool CanSocket::can_reopen() const {
  return reopen_hook_ != &CanSocket::default_reopen || interface_[0] != '\0';
}

ReadResult CanSocket::read(CanFrame& out, rcs::Nanos now) {
  // Room for a CAN FD frame, so one that slips through is seen whole and rejected by size.
  alignas(canfd_frame) std::array<std::byte, sizeof(canfd_frame)> buffer{};
  for (int skipped = 0; skipped <= kMaxSkippedPerRead; ++skipped) {
    if (fd_ < 0)
      return {ReadStatus::kClosed, 0};
    const ssize_t n = ::recv(fd_, buffer.data(), buffer.size(), MSG_DONTWAIT);
    if (n < 0) {
      const int error = errno;
      if (error == EAGAIN || error == EWOULDBLOCK)
        return {ReadStatus::kNone, 0};
      if (error == EINTR)
        continue;
      ++counters_.read_errors;
      if (is_interface_lost(error)) {
        lose_interface(error);
        return {ReadStatus::kClosed, error};
      }
      last_errno_ = error;
      return {ReadStatus::kError, error};
    }
    if (n == 0) {  // end of stream: a socketpair peer closed
      lose_interface(EPIPE);
      return {ReadStatus::kClosed, EPIPE};
    }
    ::can_frame cf;
    std::memcpy(&cf, buffer.data(), sizeof cf);
    if (static_cast<std::size_t>(n) != sizeof cf || !from_linux(cf, now, out)) {
      ++counters_.malformed;
      last_errno_ = EMSGSIZE;
      return {ReadStatus::kError, EMSGSIZE};
    }
    if (!kernel_filtering_) {
      const std::span<const CanFilter> filters(filters_.data(), filters_.size());
      const bool pass = filters_set_ ? filter_accepts(filters, error_mask_, out)
                                     : (!out.error || (out.id & error_mask_) != 0);
      if (!pass) {
        ++counters_.filtered_out;
        continue;
      }
    }
    if (out.error) {
      handle_error_frame(out);
    } else {
      ++counters_.frames_in;
    }
    return {ReadStatus::kFrame, 0};
  }
  return {ReadStatus::kNone, 0};
}

WriteResult CanSocket::write(const CanFrame& frame) {
  if (fd_ < 0)
    return {WriteStatus::kClosed, 0};
  ::can_frame cf;
  if (!to_linux(frame, cf)) {
    ++counters_.write_errors;
    return {WriteStatus::kError, EINVAL};
  }
  for (;;) {
    const ssize_t n = ::send(fd_, &cf, sizeof cf, MSG_DONTWAIT | MSG_NOSIGNAL);
    if (n == static_cast<ssize_t>(sizeof cf)) {
      ++counters_.frames_out;
      return {WriteStatus::kSent, 0};
    }
    if (n >= 0) {  // a datagram socket never sends part of a frame; count it as an error
      ++counters_.write_errors;
      return {WriteStatus::kError, EIO};
    }
    const int error = errno;
    if (error == EINTR)
      continue;
    // SocketCAN reports a full device queue as ENOBUFS rather than EAGAIN.
    if (error == EAGAIN || error == EWOULDBLOCK || error == ENOBUFS) {
      ++counters_.would_block;
      return {WriteStatus::kWouldBlock, error};
    }
    ++counters_.write_errors;
    if (is_interface_lost(error)) {
      lose_interface(error);
      return {WriteStatus::kClosed, error};
    }
    last_errno_ = error;
    return {WriteStatus::kError, error};
  }
}

PollStatus CanSocket::poll(rcs::Nanos now) {
  if (fd_ >= 0)
    return PollStatus::kOpen;
  if (close_reason_ != CloseReason::kBusOff && close_reason_ != CloseReason::kInterfaceLost)
    return PollStatus::kClosed;
  if (!reopen_scheduled_) {
    reopen_scheduled_ = true;
    next_reopen_ = now + backoff_;
    return PollStatus::kWaiting;
  }
  if (now < next_reopen_)
    return PollStatus::kWaiting;
  const int fd = reopen_hook_(reopen_context_);
  if (fd >= 0) {
    fd_ = fd;
    const CloseReason reason = close_reason_;
    if (configure_fd() == 0) {
      ++counters_.reopens;
      backoff_ = kReopenInitialBackoff;
      return PollStatus::kReopened;
    }
    ::close(fd_);
    fd_ = -1;
    close_reason_ = reason;
  } else {
    last_errno_ = -fd;
  }
  ++counters_.reopen_failures;
  backoff_ = std::min(backoff_ * 2, kReopenMaxBackoff);
  reopen_scheduled_ = true;
  next_reopen_ = now + backoff_;
  return PollStatus::kReopenFailed;
}

}  // namespace traverse::drivers::can
