// Element types for the container tests: each object counts itself while alive and carries a mark
// its destructor overwrites, so a container that destroys an element twice, destroys one it never
// built, or uses one after destroying it, shows up in errors().
#pragma once

#include <cstdint>
#include <type_traits>

namespace traverse::test {

// Copyable and movable, for containers that copy and move their elements (StaticVector,
// OverwriteRing, SpscRing). No default constructor on purpose: a container must not build an
// element it was not given.
class Tracked {
 public:
  explicit Tracked(int value) : value_(value) { ++live_; }
  Tracked(const Tracked& other) : value_(other.get()) { ++live_; }
  Tracked(Tracked&& other) noexcept : value_(other.get()) {
    other.value_ = kMovedFrom;
    ++live_;
  }
  Tracked& operator=(const Tracked& other) {
    check();
    value_ = other.get();
    return *this;
  }
  Tracked& operator=(Tracked&& other) noexcept {
    check();
    value_ = other.get();
    other.value_ = kMovedFrom;
    return *this;
  }
  ~Tracked() {
    check();
    magic_ = kDead;  // volatile: the store survives the end of the lifetime
    --live_;
  }

  int get() const {
    check();
    return value_;
  }
  void set(int value) {
    check();
    value_ = value;
  }

  // One count for the whole process, so a test calls reset() before it relies on them.
  static int live() { return live_; }
  static int errors() { return errors_; }
  static void reset() { live_ = errors_ = 0; }

 private:
  static constexpr std::uint32_t kAlive = 0xA11CE5u;
  static constexpr std::uint32_t kDead = 0xDEADu;
  // Not a value the tests store, so a moved-from element read by mistake fails a comparison.
  static constexpr int kMovedFrom = -999;

  void check() const {
    if (magic_ != kAlive)
      ++errors_;
  }

  static inline int live_ = 0;
  static inline int errors_ = 0;
  int value_;
  volatile std::uint32_t magic_ = kAlive;
};

// For containers that build elements in place (FixedPool): a copy or move the container should
// never make does not compile. Two constructor arguments, kept apart in the value, show that each
// one is forwarded to its place.
class PinnedTracked final : public Tracked {
 public:
  PinnedTracked(int a, int b) : Tracked(a * 1000 + b) {}
  PinnedTracked(const PinnedTracked&) = delete;
  PinnedTracked& operator=(const PinnedTracked&) = delete;
};

static_assert(!std::is_default_constructible_v<Tracked>);
static_assert(!std::is_copy_constructible_v<PinnedTracked>);
static_assert(!std::is_move_constructible_v<PinnedTracked>);
static_assert(!std::is_move_assignable_v<PinnedTracked>);

}  // namespace traverse::test
