// CanTxQueue: the transmit policy for commands that are re-sent every cycle (the wheel command,
// every 20 ms, paper section 5): at most one pending frame per CAN id, a newer frame replacing the
// pending one (latest wins), flushed until the socket would block. A full socket buffer thus
// delays commands but never loses the newest one. DESIGN.md sections 3 and 5.
#pragma once

#include <cstddef>
#include <cstdint>

#include "drivers/can/can_frame.hpp"
#include "drivers/can/can_socket.hpp"
#include "firmware_like/rcs/static_vector.hpp"

namespace traverse::drivers::can {

constexpr std::size_t kTxQueueCapacity = 16;  // distinct ids pending at once

enum class SubmitStatus : std::uint8_t { kQueued, kReplaced, kFull, kInvalid };

struct FlushResult {
  std::size_t sent = 0;
  WriteStatus status = WriteStatus::kSent;  // of the last write; kSent when nothing was pending
  int error = 0;
};

struct TxQueueCounters {
  std::uint64_t submitted = 0;
  std::uint64_t replaced = 0;  // older pending frames superseded (by design, not a loss)
  std::uint64_t rejected_full = 0;
  std::uint64_t sent = 0;
  std::uint64_t dropped_on_error = 0;
};

class CanTxQueue {
 public:
  // A frame with the same id and format as a pending one replaces it in place (keeping its turn);
  // otherwise it joins the end. kFull: kTxQueueCapacity distinct ids pending, nothing changed.
  SubmitStatus submit(const CanFrame& frame);
  // Writes pending frames, oldest first, until empty, kWouldBlock or kClosed (those stay
  // pending). A frame the socket refuses with kError is dropped, so one bad frame cannot wedge
  // the queue.
  FlushResult flush(CanSocket& socket);
  void clear() { pending_.clear(); }

  std::size_t size() const { return pending_.size(); }
  bool empty() const { return pending_.empty(); }
  const TxQueueCounters& counters() const { return counters_; }

 private:
  rcs::StaticVector<CanFrame, kTxQueueCapacity> pending_;
  TxQueueCounters counters_{};
};

}  // namespace traverse::drivers::can
