// OverwriteRing: a single-threaded ring of the last N elements that drops the oldest when full,
// for logs, traces and histories (cycle-time traces, pose and status histories) that must keep
// recording without allocating (DESIGN.md section 3: fixed memory, every node measures its cycle).
#pragma once

#include <cassert>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <new>
#include <type_traits>
#include <utility>

namespace traverse::rcs {

// Any N is allowed (history lengths are often decimal); indexing wraps with a compare, not a
// division. Elements are constructed in place, so T need not be default constructible.
template <class T, std::size_t N>
class OverwriteRing {
  static_assert(N > 0, "OverwriteRing needs a capacity");
  static_assert(std::is_nothrow_destructible_v<T>);

 public:
  using value_type = T;
  using size_type = std::size_t;

  OverwriteRing() noexcept = default;

  // Copies hold the same sequence (oldest first) and overwrite count; slot positions may differ.
  OverwriteRing(const OverwriteRing& other) requires std::is_copy_constructible_v<T> {
    append_all(other);
  }
  OverwriteRing& operator=(const OverwriteRing& other) requires std::is_copy_constructible_v<T> {
    if (this != &other) {
      clear();
      append_all(other);
    }
    return *this;
  }
  ~OverwriteRing() { clear(); }

  static constexpr size_type capacity() noexcept { return N; }
  size_type size() const noexcept { return size_; }
  bool empty() const noexcept { return size_ == 0; }
  bool full() const noexcept { return size_ == N; }
  // Elements dropped to make room since construction or the last clear(): what a log lost.
  std::uint64_t overwritten() const noexcept { return overwritten_; }

  // Appends as the newest element. True when the ring was full and the oldest was dropped.
  bool push(const T& value) { return emplace(value); }
  bool push(T&& value) { return emplace(std::move(value)); }

  template <class... Args>
  bool emplace(Args&&... args) {
    if (size_ < N) {
      std::construct_at(raw(wrap(head_ + size_)), std::forward<Args>(args)...);
      ++size_;
      return false;
    }
    // Full: the oldest slot becomes the newest. Built aside first, because the argument may be
    // the very element about to be dropped (ring.push(ring.front())).
    T value(std::forward<Args>(args)...);
    std::destroy_at(slot(head_));
    std::construct_at(raw(head_), std::move(value));
    head_ = wrap(head_ + 1);
    ++overwritten_;
    return true;
  }

  // Moves the oldest element into `out`. False when empty; then `out` is untouched.
  bool pop_front(T& out) noexcept(std::is_nothrow_move_assignable_v<T>) {
    if (size_ == 0)
      return false;
    out = std::move(*slot(head_));
    drop_front();
    return true;
  }

  // Discards the oldest element. False when empty.
  bool drop_front() noexcept {
    if (size_ == 0)
      return false;
    std::destroy_at(slot(head_));
    head_ = wrap(head_ + 1);
    --size_;
    return true;
  }

  void clear() noexcept {
    while (drop_front()) {
    }
    head_ = 0;
    overwritten_ = 0;
  }

  // 0 is the oldest, size() - 1 the newest.
  T& operator[](size_type i) noexcept {
    assert(i < size_);
    return *slot(wrap(head_ + i));
  }
  const T& operator[](size_type i) const noexcept {
    assert(i < size_);
    return *slot(wrap(head_ + i));
  }
  T& front() noexcept { return (*this)[0]; }
  const T& front() const noexcept { return (*this)[0]; }
  T& back() noexcept { return (*this)[size_ - 1]; }
  const T& back() const noexcept { return (*this)[size_ - 1]; }

 private:
  // Callers pass at most 2N - 2, so one subtraction brings any index back into [0, N).
  static constexpr size_type wrap(size_type i) noexcept { return i >= N ? i - N : i; }

  T* raw(size_type slot_index) noexcept { return reinterpret_cast<T*>(storage_) + slot_index; }
  T* slot(size_type slot_index) noexcept { return std::launder(raw(slot_index)); }
  const T* slot(size_type slot_index) const noexcept {
    return std::launder(reinterpret_cast<const T*>(storage_) + slot_index);
  }

  void append_all(const OverwriteRing& other) {
    for (size_type i = 0; i < other.size_; ++i) {
      std::construct_at(raw(i), other[i]);
      ++size_;
    }
    overwritten_ = other.overwritten_;
  }

  alignas(T) std::byte storage_[sizeof(T) * N];
  size_type head_ = 0;  // slot of the oldest element
  size_type size_ = 0;
  std::uint64_t overwritten_ = 0;
};

}  // namespace traverse::rcs
