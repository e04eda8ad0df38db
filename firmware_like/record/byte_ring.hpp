// A single-producer single-consumer ring of variable-length records over one buffer allocated at
// start-up: the recorder's hand-off from its cycle (the producer, inside the executive) to its
// writer thread (the consumer, outside every cycle). Issue 28: "each recorded channel is read into
// a preallocated ring ... messages that do not fit are dropped, never blocking a cycle". A record
// is contiguous: one that does not fit before the end of the buffer starts again at the front.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <memory>
#include <span>

namespace traverse::record {

class ByteRing {
 public:
  // Start-up: `bytes` is rounded up to a multiple of 8.
  explicit ByteRing(std::size_t bytes)
      : capacity_((bytes + 7) / 8 * 8), buffer_(std::make_unique<std::byte[]>(capacity_)) {}
  ByteRing(const ByteRing&) = delete;
  ByteRing& operator=(const ByteRing&) = delete;

  std::size_t capacity() const { return capacity_; }
  // Bytes held (records, their lengths and skipped ends), as the producer last published them.
  std::size_t used() const {
    return static_cast<std::size_t>(head_.load(std::memory_order_acquire) -
                                    tail_.load(std::memory_order_acquire));
  }

  // Producer: room for a record of up to `n` bytes, or null when there is none. Nothing is
  // visible to the consumer until commit().
  std::byte* reserve(std::size_t n) {
    const std::uint64_t head = head_.load(std::memory_order_relaxed);
    const std::uint64_t tail = tail_.load(std::memory_order_acquire);
    const std::size_t need = record_bytes(n);
    const std::size_t at = static_cast<std::size_t>(head % capacity_);
    const std::size_t to_end = capacity_ - at;
    const std::uint64_t free = capacity_ - (head - tail);
    skip_ = need <= to_end ? 0 : to_end;
    if (need > capacity_ || skip_ + need > free)
      return nullptr;
    reserved_at_ = skip_ == 0 ? at : 0;
    return buffer_.get() + reserved_at_ + kLengthBytes;
  }
  // Producer: publishes the reserved record with its first `n` bytes (n <= the reservation).
  void commit(std::size_t n) {
    const std::uint64_t head = head_.load(std::memory_order_relaxed);
    if (skip_ != 0)
      store_length(static_cast<std::size_t>(head % capacity_), kSkipMarker);
    store_length(reserved_at_, static_cast<std::uint32_t>(n));
    head_.store(head + skip_ + record_bytes(n), std::memory_order_release);
  }

  // Consumer: the oldest record, empty when there is none.
  std::span<const std::byte> peek() {
    for (;;) {
      const std::uint64_t tail = tail_.load(std::memory_order_relaxed);
      if (tail == head_.load(std::memory_order_acquire))
        return {};
      const std::size_t at = static_cast<std::size_t>(tail % capacity_);
      const std::uint32_t length = load_length(at);
      if (length == kSkipMarker) {
        tail_.store(tail + (capacity_ - at), std::memory_order_release);
        continue;
      }
      peeked_ = record_bytes(length);
      return std::span<const std::byte>(buffer_.get() + at + kLengthBytes, length);
    }
  }
  // Consumer: frees the record peek() returned.
  void pop() {
    tail_.store(tail_.load(std::memory_order_relaxed) + peeked_, std::memory_order_release);
  }

 private:
  static constexpr std::size_t kLengthBytes = 8;  // keeps every record 8-byte aligned
  static constexpr std::uint32_t kSkipMarker = 0xFFFFFFFFu;
  static std::size_t record_bytes(std::size_t n) { return kLengthBytes + (n + 7) / 8 * 8; }
  void store_length(std::size_t at, std::uint32_t length) {
    std::memcpy(buffer_.get() + at, &length, sizeof(length));
  }
  std::uint32_t load_length(std::size_t at) const {
    std::uint32_t length;
    std::memcpy(&length, buffer_.get() + at, sizeof(length));
    return length;
  }

  const std::size_t capacity_;
  std::unique_ptr<std::byte[]> buffer_;
  alignas(64) std::atomic<std::uint64_t> head_{0};  // producer's
  std::size_t skip_ = 0;
  std::size_t reserved_at_ = 0;
  alignas(64) std::atomic<std::uint64_t> tail_{0};  // consumer's
  std::size_t peeked_ = 0;
};

}  // namespace traverse::record
