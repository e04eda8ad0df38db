// CanSocket: a non-blocking SocketCAN raw socket (or any descriptor carrying struct can_frame the
// same way, e.g. a socketpair in host tests) with receive filters, error-frame decoding, counters
// and self-healing: on bus-off or a lost interface it closes and poll(now) reopens with backoff.
// DESIGN.md sections 3 (fixed memory, errors are values) and 5 (the vehicle boundary).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

#include "drivers/can/can_frame.hpp"
#include "firmware_like/rcs/static_vector.hpp"
#include "firmware_like/rcs/time.hpp"

namespace traverse::drivers::can {

constexpr std::size_t kMaxFilters = 16;
constexpr std::size_t kMaxInterfaceName = 16;  // IFNAMSIZ, with the terminating zero
constexpr rcs::Nanos kReopenInitialBackoff = 100 * rcs::kNanosPerMilli;
constexpr rcs::Nanos kReopenMaxBackoff = 5 * rcs::kNanosPerSecond;
// Frames rejected by the software filter that one read() skips before reporting kNone, so a
// flood of unwanted frames cannot hold a cycle.
constexpr int kMaxSkippedPerRead = 64;
// All error classes (CAN_ERR_MASK): what enable_error_frames() asks for by default.
constexpr std::uint32_t kAllErrors = kErrorClassMask;
// The error classes of <linux/can/error.h> a driver of the drive base asks for: controller
// problems (warning and passive levels, overflows), bus-off, and the controller's restart.
constexpr std::uint32_t kErrorClassController = 0x004U;  // CAN_ERR_CRTL
constexpr std::uint32_t kErrorClassBusOff = 0x040U;      // CAN_ERR_BUSOFF
constexpr std::uint32_t kErrorClassRestarted = 0x100U;   // CAN_ERR_RESTARTED
constexpr std::uint32_t kBusStateErrors =
    kErrorClassController | kErrorClassBusOff | kErrorClassRestarted;

// A CAN_RAW filter with the kernel's semantics: a frame passes when
// (frame_can_id & mask) == (id & mask), can_id words including the EFF/RTR flag bits;
// kInvFilter in `id` inverts the test.
struct CanFilter {
  std::uint32_t id = 0;
  std::uint32_t mask = 0;
};

// Exactly one 11-bit id (data and remote frames, never an extended frame with the same bits).
constexpr CanFilter standard_id_filter(std::uint32_t id) {
  return {id & kStandardIdMask, kStandardIdMask | kEffFlag};
}
constexpr CanFilter extended_id_filter(std::uint32_t id) {
  return {(id & kExtendedIdMask) | kEffFlag, kExtendedIdMask | kEffFlag};
}

// The software version of the kernel's CAN_RAW receive test (net/can/af_can.c), used when the
// descriptor is not a CAN socket. `error_mask` selects error frames (CAN_RAW_ERR_FILTER); filters
// never pass error frames. An empty filter list passes no data frame (as setting zero filters
// does); a socket that never had filters set passes everything.
bool filter_accepts(std::span<const CanFilter> filters, std::uint32_t error_mask,
                    const CanFrame& frame);

enum class BusState : std::uint8_t { kActive, kWarning, kPassive, kBusOff };

// One error frame decoded (<linux/can/error.h>).
struct ErrorFrameInfo {
  bool tx_timeout = false;
  bool lost_arbitration = false;
  bool controller = false;
  bool protocol = false;
  bool transceiver = false;
  bool no_ack = false;
  bool bus_off = false;
  bool bus_error = false;
  bool restarted = false;
  bool rx_overflow = false;
  bool tx_overflow = false;
  bool has_counters = false;  // CAN_ERR_CNT: tx/rx error counters valid
  std::uint8_t tx_error_count = 0;
  std::uint8_t rx_error_count = 0;
  // The state this frame reports (kActive when it reports no state change).
  BusState state = BusState::kActive;
  bool state_changed = false;
};
ErrorFrameInfo decode_error_frame(const CanFrame& frame);

struct CanCounters {
  std::uint64_t frames_in = 0;  // data and remote frames returned by read()
  std::uint64_t frames_out = 0;
  std::uint64_t would_block = 0;  // writes refused because the transmit queue was full
  std::uint64_t filtered_out = 0;
  std::uint64_t malformed = 0;  // reads of the wrong size or length
  std::uint64_t read_errors = 0;
  std::uint64_t write_errors = 0;
  std::uint64_t error_frames = 0;
  std::uint64_t bus_off = 0;
  std::uint64_t error_passive = 0;
  std::uint64_t error_warning = 0;
  std::uint64_t restarted = 0;
  std::uint64_t tx_timeout = 0;
  std::uint64_t lost_arbitration = 0;
  std::uint64_t protocol_errors = 0;
  std::uint64_t no_ack = 0;
  std::uint64_t controller_overflow = 0;
  std::uint64_t interface_lost = 0;  // ENETDOWN/ENODEV/EBADF/EPIPE/end of stream
  std::uint64_t reopens = 0;
  std::uint64_t reopen_failures = 0;
};

enum class ReadStatus : std::uint8_t { kFrame, kNone, kError, kClosed };
struct ReadResult {
  ReadStatus status = ReadStatus::kNone;
  int error = 0;  // errno when kError
};

enum class WriteStatus : std::uint8_t { kSent, kWouldBlock, kError, kClosed };
struct WriteResult {
  WriteStatus status = WriteStatus::kSent;
  int error = 0;
};

// kClosed: closed by the caller (or never opened), so poll() does not reopen.
enum class PollStatus : std::uint8_t { kOpen, kWaiting, kReopened, kReopenFailed, kClosed };

// Why a socket is closed and waiting for poll() to reopen it.
enum class CloseReason : std::uint8_t { kNone, kBusOff, kInterfaceLost, kByCaller };

// Supplies a new descriptor on reopen: returns an fd (owned by the socket) or -errno. A plain
// function pointer with a context, so no std::function on the recovery path.
using ReopenHook = int (*)(void* context);

// Opens a raw CAN socket on `interface`, bound by ifindex, non-blocking. Returns fd or -errno.
// Allocation-free (ioctl SIOCGIFINDEX, not if_nametoindex), so reopen may use it.
int open_can_raw(std::string_view interface);

class CanSocket {
 public:
  CanSocket() = default;
  ~CanSocket();
  CanSocket(const CanSocket&) = delete;
  CanSocket& operator=(const CanSocket&) = delete;

  // Start-up. 0 or errno. Reopens later use the same interface.
  int open(std::string_view interface);
  // Runs on any descriptor carrying struct can_frame as a raw CAN socket does (made
  // non-blocking here; owned from now on). A CAN socket gets kernel filters, anything else the
  // software filter. 0 or errno.
  int adopt(int fd);
  // Replaces how poll() gets a new descriptor (default: open_can_raw on the interface name).
  void set_reopen_hook(ReopenHook hook, void* context);

  // Kept across reopens. False (nothing changed) when more than kMaxFilters, or when the kernel
  // refuses them (errno in last_errno()).
  bool set_filters(std::span<const CanFilter> filters);
  // Pass everything again (the state before any set_filters).
  void clear_filters();
  // CAN_RAW_ERR_FILTER; 0 disables error frames. Kept across reopens.
  bool enable_error_frames(std::uint32_t error_mask = kAllErrors);

  // Non-blocking. kFrame: `out` holds a frame stamped `now` (error frames are returned too,
  // after being decoded into bus_state() and the counters). Bus-off and a lost interface close
  // the socket; then kClosed until poll() reopens it. A socket that cannot reopen (adopted, with
  // no reopen hook and no interface name: e.g. the lockstep runner's socketpair) stays open on
  // bus-off, in BusState::kBusOff until an error frame reports the restart: closing would lose
  // its only link for good.
  ReadResult read(CanFrame& out, rcs::Nanos now = 0);
  // Non-blocking. A full transmit queue (EAGAIN, or ENOBUFS which SocketCAN returns) is
  // kWouldBlock: the frame was not sent.
  WriteResult write(const CanFrame& frame);

  // Call every cycle with the caller's time. While closed: the first call schedules a reopen one
  // backoff ahead; each failed attempt doubles the backoff up to kReopenMaxBackoff; success
  // resets it to kReopenInitialBackoff.
  PollStatus poll(rcs::Nanos now);
  // kBusOff and kInterfaceLost let poll() reopen; kByCaller stays closed until open()/adopt().
  void close(CloseReason reason = CloseReason::kByCaller);

  bool is_open() const { return fd_ >= 0; }
  // Whether poll() has a way to get a new descriptor (a reopen hook, or an interface name).
  bool can_reopen() const;
  int fd() const { return fd_; }
  bool kernel_filtering() const { return kernel_filtering_; }
  BusState bus_state() const { return bus_state_; }
  CloseReason close_reason() const { return close_reason_; }
  rcs::Nanos backoff() const { return backoff_; }
  rcs::Nanos next_reopen() const { return next_reopen_; }
  const CanCounters& counters() const { return counters_; }
  const ErrorFrameInfo& last_error_frame() const { return last_error_frame_; }
  int last_errno() const { return last_errno_; }

 private:
  int configure_fd();
  bool apply_kernel_filters();
  void handle_error_frame(const CanFrame& frame);
  void lose_interface(int error);
  static int default_reopen(void* self);

  int fd_ = -1;
  std::array<char, kMaxInterfaceName> interface_{};
  bool kernel_filtering_ = false;
  bool filters_set_ = false;
  rcs::StaticVector<CanFilter, kMaxFilters> filters_;
  std::uint32_t error_mask_ = 0;
  ReopenHook reopen_hook_ = &CanSocket::default_reopen;
  void* reopen_context_ = this;
  CloseReason close_reason_ = CloseReason::kNone;
  bool reopen_scheduled_ = false;
  rcs::Nanos next_reopen_ = 0;
  rcs::Nanos backoff_ = kReopenInitialBackoff;
  BusState bus_state_ = BusState::kActive;
  ErrorFrameInfo last_error_frame_{};
  CanCounters counters_{};
  int last_errno_ = 0;
};

}  // namespace traverse::drivers::can
