// StaticVector: a vector with its capacity fixed at compile time and its elements stored inside
// the object, for cycle paths that must not allocate (DESIGN.md section 3: fixed memory).
// For trivially copyable T it is itself trivially copyable, so messages may embed it (section 4).
#pragma once

#include <cassert>
#include <cstddef>
#include <memory>
#include <new>
#include <type_traits>
#include <utility>

namespace traverse::rcs {

template <class T, std::size_t N>
class StaticVector {
  static_assert(N > 0, "StaticVector needs a capacity");
  static_assert(std::is_object_v<T> && !std::is_const_v<T>, "StaticVector holds mutable objects");

  // Trivial T: copies and destruction are plain bytes, so the whole vector stays trivially
  // copyable and a moved-from vector keeps its elements, as for std::array.
  static constexpr bool kTrivial = std::is_trivially_copyable_v<T>;

 public:
  using value_type = T;
  using size_type = std::size_t;
  using reference = T&;
  using const_reference = const T&;
  using iterator = T*;
  using const_iterator = const T*;

  // Storage is zeroed so that a message carrying a StaticVector has deterministic bytes on the
  // wire and in lockstep logs, whatever its size.
  StaticVector() noexcept = default;

  StaticVector(const StaticVector&) requires kTrivial = default;
  StaticVector(const StaticVector& other) noexcept(
      std::is_nothrow_copy_constructible_v<T>) requires(!kTrivial &&
                                                        std::is_copy_constructible_v<T>) {
    append_all(other);
  }

  StaticVector(StaticVector&&) requires kTrivial = default;
  // The source keeps its size with moved-from elements, the same as the trivial case.
  StaticVector(StaticVector&& other) noexcept(std::is_nothrow_move_constructible_v<T>) requires(
      !kTrivial && std::is_move_constructible_v<T>) {
    append_all(std::move(other));
  }

  StaticVector& operator=(const StaticVector&) requires kTrivial = default;
  StaticVector& operator=(const StaticVector& other) noexcept(
      std::is_nothrow_copy_constructible_v<T>) requires(!kTrivial &&
                                                        std::is_copy_constructible_v<T>) {
    if (this != &other) {
      clear();
      append_all(other);
    }
    return *this;
  }

  StaticVector& operator=(StaticVector&&) requires kTrivial = default;
  StaticVector& operator=(StaticVector&& other) noexcept(
      std::is_nothrow_move_constructible_v<T>) requires(!kTrivial &&
                                                        std::is_move_constructible_v<T>) {
    if (this != &other) {
      clear();
      append_all(std::move(other));
    }
    return *this;
  }

  ~StaticVector() requires kTrivial = default;
  ~StaticVector() { clear(); }

  static constexpr size_type capacity() noexcept { return N; }
  static constexpr size_type max_size() noexcept { return N; }
  size_type size() const noexcept { return size_; }
  bool empty() const noexcept { return size_ == 0; }
  bool full() const noexcept { return size_ == N; }

  // False when full; then nothing is constructed and the vector is unchanged.
  bool push_back(const T& value) { return emplace_back(value); }
  bool push_back(T&& value) { return emplace_back(std::move(value)); }

  template <class... Args>
  bool emplace_back(Args&&... args) {
    if (size_ == N)
      return false;
    std::construct_at(end_ptr(), std::forward<Args>(args)...);
    ++size_;
    return true;
  }

  // False when empty.
  bool pop_back() noexcept {
    if (size_ == 0)
      return false;
    --size_;
    std::destroy_at(slot(size_));
    return true;
  }

  void clear() noexcept {
    if constexpr (!std::is_trivially_destructible_v<T>) {
      // Oldest first, as libstdc++ does. (A reverse loop here draws a false GCC 12 -O3
      // -Waggressive-loop-optimizations error.)
      const size_type n = size_;
      for (size_type i = 0; i < n; ++i)
        std::destroy_at(slot(i));
    }
    size_ = 0;
  }

  // Removes element `index`, shifting the later ones down (order kept, O(size)).
  // False when index is out of range.
  bool erase(size_type index) noexcept(std::is_nothrow_move_assignable_v<T>) {
    if (index >= size_)
      return false;
    const size_type n = size_;
    for (size_type i = index + 1; i < n; ++i)
      *slot(i - 1) = std::move(*slot(i));
    return pop_back();
  }

  // Removes element `index` by moving the last element into its place (order lost, O(1)).
  bool erase_unordered(size_type index) noexcept(std::is_nothrow_move_assignable_v<T>) {
    if (index >= size_)
      return false;
    if (index != size_ - 1)
      *slot(index) = std::move(*slot(size_ - 1));
    return pop_back();
  }

  T& operator[](size_type i) noexcept {
    assert(i < size_);
    return *slot(i);
  }
  const T& operator[](size_type i) const noexcept {
    assert(i < size_);
    return *slot(i);
  }
  T& front() noexcept { return (*this)[0]; }
  const T& front() const noexcept { return (*this)[0]; }
  T& back() noexcept { return (*this)[size_ - 1]; }
  const T& back() const noexcept { return (*this)[size_ - 1]; }

  T* data() noexcept { return reinterpret_cast<T*>(storage_); }
  const T* data() const noexcept { return reinterpret_cast<const T*>(storage_); }
  iterator begin() noexcept { return data(); }
  iterator end() noexcept { return data() + size_; }
  const_iterator begin() const noexcept { return data(); }
  const_iterator end() const noexcept { return data() + size_; }
  const_iterator cbegin() const noexcept { return data(); }
  const_iterator cend() const noexcept { return data() + size_; }

  friend bool operator==(const StaticVector& a, const StaticVector& b) requires
      requires(const T& x) {
    x == x;
  }
  {
    if (a.size_ != b.size_)
      return false;
    for (size_type i = 0; i < a.size_; ++i) {
      if (!(*a.slot(i) == *b.slot(i)))
        return false;
    }
    return true;
  }

 private:
  // Element i lives at byte i * sizeof(T); launder because the object was created there by
  // placement, not as part of the byte array.
  T* slot(size_type i) noexcept { return std::launder(reinterpret_cast<T*>(storage_) + i); }
  const T* slot(size_type i) const noexcept {
    return std::launder(reinterpret_cast<const T*>(storage_) + i);
  }
  T* end_ptr() noexcept { return reinterpret_cast<T*>(storage_) + size_; }

  void append_all(const StaticVector& other) {
    for (const T& v : other) {
      std::construct_at(end_ptr(), v);
      ++size_;
    }
  }
  void append_all(StaticVector&& other) {
    for (T& v : other) {
      std::construct_at(end_ptr(), std::move(v));
      ++size_;
    }
  }

  alignas(T) std::byte storage_[sizeof(T) * N]{};
  size_type size_ = 0;
};

}  // namespace traverse::rcs
