// FixedPool: N slots of T reserved inside the object, handed out and taken back in O(1), for the
// pooled objects of DESIGN.md section 3 (ground colour models, terrain models, trajectories).
// Objects can be named by small indices, so messages and maps refer to them without pointers.
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <new>
#include <type_traits>
#include <utility>

namespace traverse::rcs {

enum class PoolError : std::uint8_t {
  kNone = 0,
  kExhausted,    // acquire: every slot is in use
  kNotFromPool,  // release: the pointer or index does not name a slot of this pool
  kNotInUse,     // release: the slot is already free (double free)
};

constexpr const char* to_string(PoolError e) noexcept {
  switch (e) {
    case PoolError::kNone:
      return "none";
    case PoolError::kExhausted:
      return "exhausted";
    case PoolError::kNotFromPool:
      return "not from pool";
    case PoolError::kNotInUse:
      return "not in use";
  }
  return "unknown";
}

// The smallest index type that can name every slot and still leave a value for "no slot".
template <std::size_t N>
using PoolIndexFor = std::conditional_t<(N < std::numeric_limits<std::uint16_t>::max()),
                                        std::uint16_t, std::uint32_t>;

template <class T, class Index>
struct PoolAcquire {
  T* ptr = nullptr;  // null unless error == kNone
  Index index = std::numeric_limits<Index>::max();
  PoolError error = PoolError::kNone;

  bool ok() const noexcept { return error == PoolError::kNone; }
  explicit operator bool() const noexcept { return ok(); }
};

template <class T, std::size_t N>
class FixedPool {
  static_assert(N > 0, "FixedPool needs a capacity");
  static_assert(N < std::numeric_limits<std::uint32_t>::max(), "FixedPool indices are 32-bit");
  static_assert(std::is_nothrow_destructible_v<T>);

 public:
  using value_type = T;
  using Index = PoolIndexFor<N>;
  using Acquire = PoolAcquire<T, Index>;
  static constexpr Index kNoIndex = std::numeric_limits<Index>::max();

  FixedPool() noexcept {
    for (std::size_t i = 0; i < N; ++i)
      slots_[i].next = static_cast<Index>(i + 1);
    slots_[N - 1].next = kNoIndex;
  }
  // Objects are referred to by address, so the pool itself never moves.
  FixedPool(const FixedPool&) = delete;
  FixedPool& operator=(const FixedPool&) = delete;
  ~FixedPool() { release_all(); }

  static constexpr std::size_t capacity() noexcept { return N; }
  std::size_t in_use() const noexcept { return in_use_; }
  std::size_t available() const noexcept { return N - in_use_; }
  bool empty() const noexcept { return in_use_ == 0; }
  bool full() const noexcept { return in_use_ == N; }

  // Constructs a T from args in a free slot. The most recently released slot is reused first (it
  // is the likeliest to be in cache). T's constructor is expected not to throw.
  template <class... Args>
  Acquire acquire(Args&&... args) {
    if (free_head_ == kNoIndex)
      return Acquire{nullptr, kNoIndex, PoolError::kExhausted};
    const Index index = free_head_;
    Slot& s = slots_[index];
    free_head_ = s.next;  // read before the object overwrites it
    T* p = std::construct_at(&s.value, std::forward<Args>(args)...);
    set_used(index, true);
    ++in_use_;
    return Acquire{p, index, PoolError::kNone};
  }

  // Destroys the object and frees its slot. Foreign, interior and already-free pointers are
  // refused with an error and change nothing.
  PoolError release(const T* p) noexcept {
    const Index index = index_of_slot(p);
    if (index == kNoIndex)
      return PoolError::kNotFromPool;
    return release_at(index);
  }

  PoolError release_at(Index index) noexcept {
    if (index >= N)
      return PoolError::kNotFromPool;
    if (!is_used(index))
      return PoolError::kNotInUse;
    Slot& s = slots_[index];
    std::destroy_at(&s.value);
    s.next = free_head_;
    free_head_ = index;
    set_used(index, false);
    --in_use_;
    return PoolError::kNone;
  }

  // Destroys every live object (start-up and shutdown; O(N)).
  void release_all() noexcept {
    for (std::size_t i = 0; i < N && in_use_ > 0; ++i) {
      if (is_used(i))
        release_at(static_cast<Index>(i));
    }
  }

  // Index of a live object, or kNoIndex for a pointer that is not one.
  Index index_of(const T* p) const noexcept {
    const Index index = index_of_slot(p);
    return (index != kNoIndex && is_used(index)) ? index : kNoIndex;
  }

  // The live object at index, or null when the index is out of range or its slot is free.
  T* at(Index index) noexcept { return is_live(index) ? &slots_[index].value : nullptr; }
  const T* at(Index index) const noexcept {
    return is_live(index) ? &slots_[index].value : nullptr;
  }

  bool is_live(Index index) const noexcept { return index < N && is_used(index); }
  bool owns(const T* p) const noexcept { return index_of(p) != kNoIndex; }

 private:
  // A free slot holds the index of the next free slot; a used slot holds the object.
  union Slot {
    Slot() noexcept : next(kNoIndex) {}
    ~Slot() {}
    T value;
    Index next;
  };

  // Compares addresses as integers: ordering pointers into different objects is unspecified, and
  // a foreign pointer is exactly the case to detect.
  Index index_of_slot(const T* p) const noexcept {
    const auto addr = reinterpret_cast<std::uintptr_t>(p);
    const auto base = reinterpret_cast<std::uintptr_t>(&slots_[0]);
    if (addr < base)
      return kNoIndex;
    const std::uintptr_t offset = addr - base;
    if (offset >= sizeof(slots_) || offset % sizeof(Slot) != 0)
      return kNoIndex;
    return static_cast<Index>(offset / sizeof(Slot));
  }

  static constexpr std::size_t kWordBits = 32;
  bool is_used(std::size_t i) const noexcept {
    return (used_[i / kWordBits] >> (i % kWordBits)) & 1u;
  }
  void set_used(std::size_t i, bool used) noexcept {
    const std::uint32_t bit = std::uint32_t{1} << (i % kWordBits);
    if (used) {
      used_[i / kWordBits] |= bit;
    } else {
      used_[i / kWordBits] &= ~bit;
    }
  }

  Slot slots_[N];
  std::uint32_t used_[(N + kWordBits - 1) / kWordBits] = {};  // double-free detection
  Index free_head_ = 0;
  std::size_t in_use_ = 0;
};

}  // namespace traverse::rcs
