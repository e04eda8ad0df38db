// Latest-wins transmit queue (DESIGN.md section 5).
#include "drivers/can/can_tx_queue.hpp"

namespace traverse::drivers::can {

SubmitStatus CanTxQueue::submit(const CanFrame& frame) {
  if (!is_valid(frame))
    return SubmitStatus::kInvalid;
  ++counters_.submitted;
  const std::uint32_t key = raw_can_id(frame);
  for (CanFrame& pending : pending_) {
    if (raw_can_id(pending) == key) {
      pending = frame;
      ++counters_.replaced;
      return SubmitStatus::kReplaced;
    }
  }
  if (!pending_.push_back(frame)) {
    ++counters_.rejected_full;
    return SubmitStatus::kFull;
  }
  return SubmitStatus::kQueued;
}

FlushResult CanTxQueue::flush(CanSocket& socket) {
  FlushResult result;
  std::size_t done = 0;
  while (done < pending_.size()) {
    const WriteResult w = socket.write(pending_[done]);
    result.status = w.status;
    result.error = w.error;
    if (w.status == WriteStatus::kWouldBlock || w.status == WriteStatus::kClosed)
      break;
    if (w.status == WriteStatus::kSent) {
      ++result.sent;
      ++counters_.sent;
    } else {
      ++counters_.dropped_on_error;
    }
    ++done;
  }
  // Order kept: erase from the front (capacity is small).
  for (std::size_t i = 0; i < done; ++i)
    pending_.erase(0);
  return result;
}

}  // namespace traverse::drivers::can
