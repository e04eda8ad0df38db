// Fixed-size, log-linear histogram of wake-up lateness (or any non-negative duration in ns), for
// p50/p99/p99.9/max without storing samples. Used by the executive's per-group statistics and the
// wake-up latency benchmark (DESIGN.md section 3: bounded time, measured).
#pragma once

#include <array>
#include <atomic>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "firmware_like/rcs/time.hpp"

namespace traverse::rcs {

// 16 linear bins per power of two: any reported percentile is the upper edge of its bin, so it
// overstates the true value by at most 1/16 (6.25 %) and never understates it. Values of 2^40 ns
// (about 18 minutes) and more share the last bin; max() stays exact.
//
// One writer, any number of readers: counters are relaxed atomics, so another thread may read a
// live histogram race-free (a read during a write may see the newest sample in some fields only).
class LatencyHistogram {
 public:
  static constexpr int kSubBits = 4;
  static constexpr std::int64_t kSub = std::int64_t{1} << kSubBits;
  static constexpr int kTopExponent = 40;
  static constexpr std::size_t kBins =
      static_cast<std::size_t>(kSub + (kTopExponent - kSubBits) * kSub);

  LatencyHistogram() = default;
  LatencyHistogram(const LatencyHistogram& other) { copy_from(other); }
  LatencyHistogram& operator=(const LatencyHistogram& other) {
    if (this != &other)
      copy_from(other);
    return *this;
  }

  // Negative values (an early wake-up) count as 0 and in negatives().
  void record(Nanos value) {
    if (value < 0) {
      bump(negatives_);
      value = 0;
    }
    bump(bins_[bin_of(value)]);
    bump(count_);
    total_.store(total_.load(std::memory_order_relaxed) + value, std::memory_order_relaxed);
    if (value > max_.load(std::memory_order_relaxed)) {
      max_.store(value, std::memory_order_relaxed);
    }
  }

  // p in percent, 0..100: the smallest bin edge at or below which p % of the samples lie, capped
  // at max(). 0 when empty.
  Nanos percentile(double p) const {
    std::uint64_t total = 0;
    for (const auto& b : bins_)
      total += b.load(std::memory_order_relaxed);
    if (total == 0)
      return 0;
    if (p < 0.0)
      p = 0.0;
    if (p > 100.0)
      p = 100.0;
    auto rank = static_cast<std::uint64_t>(std::ceil(p / 100.0 * static_cast<double>(total)));
    if (rank < 1)
      rank = 1;
    if (rank > total)
      rank = total;
    std::uint64_t seen = 0;
    const Nanos top = max();
    for (std::size_t i = 0; i < kBins; ++i) {
      seen += bins_[i].load(std::memory_order_relaxed);
      if (seen >= rank) {
        if (i == kBins - 1)
          return top;  // the overflow bin has no upper edge
        const Nanos edge = upper_edge(i);
        return edge < top ? edge : top;
      }
    }
    return top;
  }

  Nanos max() const { return max_.load(std::memory_order_relaxed); }
  std::uint64_t count() const { return count_.load(std::memory_order_relaxed); }
  std::uint64_t negatives() const { return negatives_.load(std::memory_order_relaxed); }
  Nanos mean() const {
    const std::uint64_t n = count();
    return n == 0 ? 0 : total_.load(std::memory_order_relaxed) / static_cast<Nanos>(n);
  }
  std::uint64_t bin_count(std::size_t bin) const {
    return bin < kBins ? bins_[bin].load(std::memory_order_relaxed) : 0;
  }

  void reset() {
    for (auto& b : bins_)
      b.store(0, std::memory_order_relaxed);
    count_.store(0, std::memory_order_relaxed);
    negatives_.store(0, std::memory_order_relaxed);
    total_.store(0, std::memory_order_relaxed);
    max_.store(0, std::memory_order_relaxed);
  }

  static constexpr std::size_t bin_of(Nanos value) {
    if (value < kSub)
      return static_cast<std::size_t>(value < 0 ? 0 : value);
    int exponent = 63 - __builtin_clzll(static_cast<unsigned long long>(value));
    if (exponent >= kTopExponent)
      return kBins - 1;
    const auto sub = static_cast<std::int64_t>((value >> (exponent - kSubBits)) & (kSub - 1));
    return static_cast<std::size_t>(kSub + (exponent - kSubBits) * kSub + sub);
  }
  // Largest value that falls in the bin.
  static constexpr Nanos upper_edge(std::size_t bin) {
    const auto b = static_cast<std::int64_t>(bin);
    if (b < kSub)
      return b;
    const std::int64_t exponent = (b - kSub) / kSub + kSubBits;
    const std::int64_t sub = (b - kSub) % kSub;
    const int shift = static_cast<int>(exponent - kSubBits);
    return ((kSub + sub) << shift) + (std::int64_t{1} << shift) - 1;
  }

 private:
  template <class T>
  static void bump(std::atomic<T>& counter) {
    // Single writer: a plain load and store, no locked read-modify-write on the cycle path.
    counter.store(counter.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
  }
  void copy_from(const LatencyHistogram& other) {
    for (std::size_t i = 0; i < kBins; ++i) {
      bins_[i].store(other.bins_[i].load(std::memory_order_relaxed), std::memory_order_relaxed);
    }
    count_.store(other.count(), std::memory_order_relaxed);
    negatives_.store(other.negatives(), std::memory_order_relaxed);
    total_.store(other.total_.load(std::memory_order_relaxed), std::memory_order_relaxed);
    max_.store(other.max(), std::memory_order_relaxed);
  }

  std::array<std::atomic<std::uint64_t>, kBins> bins_{};
  std::atomic<std::uint64_t> count_{0};
  std::atomic<std::uint64_t> negatives_{0};
  std::atomic<Nanos> total_{0};
  std::atomic<Nanos> max_{0};
};

}  // namespace traverse::rcs
