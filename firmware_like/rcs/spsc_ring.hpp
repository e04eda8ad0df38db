// SpscRing: a lock-free bounded queue for exactly one producer thread and one consumer thread,
// with in-object storage, for hand-offs between a driver thread and a node or between rate groups
// (DESIGN.md section 3: fixed memory, the executive owns every thread; section 4: queued data).
#pragma once

#include <atomic>
#include <cstddef>
#include <memory>
#include <new>
#include <type_traits>
#include <utility>

namespace traverse::rcs {

// Kept a constant rather than std::hardware_destructive_interference_size, whose value may differ
// between translation units and compilers (GCC warns about it in headers). 64 bytes is the line
// size of the x86-64 hosts and of the Cortex-A cores on the boards.
inline constexpr std::size_t kCacheLineBytes = 64;

// All N slots are usable. N must be a power of two: head and tail are free-running counters that
// wrap at the width of size_t (after 2^32 items on armhf), and the slot of a counter is taken with
// a mask, which stays consistent across that wrap only when N divides 2^width.
template <class T, std::size_t N>
class SpscRing {
  static_assert(N > 0 && (N & (N - 1)) == 0, "SpscRing capacity must be a power of two");
  static_assert(std::is_nothrow_destructible_v<T>);
  static_assert(std::atomic<std::size_t>::is_always_lock_free);

 public:
  using value_type = T;

  SpscRing() noexcept = default;
  SpscRing(const SpscRing&) = delete;
  SpscRing& operator=(const SpscRing&) = delete;
  // Runs when neither side is active any more; destroys what was never popped.
  ~SpscRing() {
    if constexpr (!std::is_trivially_destructible_v<T>) {
      while (discard_front()) {
      }
    }
  }

  static constexpr std::size_t capacity() noexcept { return N; }

  // Producer side. False when full; then nothing is stored.
  bool try_push(const T& value) { return try_emplace(value); }
  bool try_push(T&& value) { return try_emplace(std::move(value)); }

  template <class... Args>
  bool try_emplace(Args&&... args) {
    const std::size_t tail = tail_.load(std::memory_order_relaxed);
    if (tail - head_cache_ == N) {
      // Acquire pairs with the consumer's release of head_: the slot it freed is no longer read.
      head_cache_ = head_.load(std::memory_order_acquire);
      if (tail - head_cache_ == N)
        return false;
    }
    std::construct_at(slot_ptr(tail), std::forward<Args>(args)...);
    tail_.store(tail + 1, std::memory_order_release);
    return true;
  }

  // Consumer side. False when empty; then `out` is untouched.
  bool try_pop(T& out) noexcept(std::is_nothrow_move_assignable_v<T>) {
    const std::size_t head = head_.load(std::memory_order_relaxed);
    if (head == tail_cache_) {
      // Acquire pairs with the producer's release of tail_: the element is fully constructed.
      tail_cache_ = tail_.load(std::memory_order_acquire);
      if (head == tail_cache_)
        return false;
    }
    T* p = std::launder(slot_ptr(head));
    out = std::move(*p);
    std::destroy_at(p);
    head_.store(head + 1, std::memory_order_release);
    return true;
  }

  // Either side, or a third thread for monitoring: exact when the other side is idle, otherwise a
  // value the queue held at some moment during the call.
  std::size_t size_approx() const noexcept {
    // Head first: head only grows and never passes tail, so tail read later is >= it.
    const std::size_t head = head_.load(std::memory_order_acquire);
    const std::size_t tail = tail_.load(std::memory_order_acquire);
    const std::size_t n = tail - head;
    return n > N ? N : n;
  }
  bool empty_approx() const noexcept { return size_approx() == 0; }

 private:
  T* slot_ptr(std::size_t counter) noexcept {
    return reinterpret_cast<T*>(storage_) + (counter & (N - 1));
  }

  bool discard_front() noexcept {
    const std::size_t head = head_.load(std::memory_order_relaxed);
    if (head == tail_.load(std::memory_order_acquire))
      return false;
    std::destroy_at(std::launder(slot_ptr(head)));
    head_.store(head + 1, std::memory_order_relaxed);
    return true;
  }

  // Each index sits on its own cache line with the copy of the other index that its owner keeps,
  // so the two threads share a line only when one must refresh its view of the other.
  alignas(kCacheLineBytes) std::atomic<std::size_t> tail_{0};  // written by the producer
  std::size_t head_cache_ = 0;                                 // producer's view of head_
  alignas(kCacheLineBytes) std::atomic<std::size_t> head_{0};  // written by the consumer
  std::size_t tail_cache_ = 0;                                 // consumer's view of tail_
  alignas(kCacheLineBytes) alignas(T) std::byte storage_[sizeof(T) * N];
};

}  // namespace traverse::rcs
