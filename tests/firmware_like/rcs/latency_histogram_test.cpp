// The lateness histogram: bin edges bound every value within 1/16, percentiles have known answers.
#include "firmware_like/rcs/latency_histogram.hpp"

#include <gtest/gtest.h>

#include <cstdint>

#include "tests/support/alloc_guard.hpp"

namespace traverse::rcs {
namespace {

using H = LatencyHistogram;

TEST(LatencyHistogram, EmptyReportsZero) {
  H h;
  EXPECT_EQ(h.count(), 0u);
  EXPECT_EQ(h.percentile(50), 0);
  EXPECT_EQ(h.max(), 0);
  EXPECT_EQ(h.mean(), 0);
}

TEST(LatencyHistogram, BinsBoundEveryValueWithinOneSixteenth) {
  for (Nanos v = 0; v < (Nanos{1} << 40); v = v + 1 + v / 7) {
    const std::size_t bin = H::bin_of(v);
    ASSERT_LT(bin, H::kBins);
    const Nanos edge = H::upper_edge(bin);
    ASSERT_GE(edge, v);
    ASSERT_LE(static_cast<double>(edge - v), static_cast<double>(v) / 16.0 + 1.0) << v;
    if (bin > 0) {
      ASSERT_LT(H::upper_edge(bin - 1), v) << v;
    }
  }
  EXPECT_EQ(H::bin_of(Nanos{1} << 50), H::kBins - 1);
}

TEST(LatencyHistogram, SmallValuesAreExact) {
  H h;
  for (Nanos v = 0; v < 16; ++v)
    h.record(v);
  EXPECT_EQ(h.count(), 16u);
  EXPECT_EQ(h.percentile(50), 7);  // rank 8 of 0..15
  EXPECT_EQ(h.percentile(100), 15);
  EXPECT_EQ(h.percentile(0), 0);
  EXPECT_EQ(h.max(), 15);
}

TEST(LatencyHistogram, PercentilesOfAUniformSpread) {
  H h;
  for (Nanos us = 1; us <= 1000; ++us)
    h.record(us * kNanosPerMicro);  // 1 us .. 1 ms
  EXPECT_EQ(h.count(), 1000u);
  EXPECT_EQ(h.max(), kNanosPerMilli);
  EXPECT_EQ(h.mean(), 500'500);
  const auto near = [](Nanos got, Nanos want) {
    return got >= want && static_cast<double>(got) <= static_cast<double>(want) * 1.0625;
  };
  EXPECT_TRUE(near(h.percentile(50), 500'000)) << h.percentile(50);
  EXPECT_TRUE(near(h.percentile(99), 990'000)) << h.percentile(99);
  EXPECT_TRUE(near(h.percentile(99.9), 999'000)) << h.percentile(99.9);
  EXPECT_EQ(h.percentile(100), kNanosPerMilli);  // capped at the exact maximum
}

TEST(LatencyHistogram, NegativesCountAsZeroAndHugeValuesKeepTheirMax) {
  H h;
  h.record(-20);
  h.record(Nanos{1} << 45);
  EXPECT_EQ(h.negatives(), 1u);
  EXPECT_EQ(h.percentile(50), 0);
  EXPECT_EQ(h.percentile(100), Nanos{1} << 45);
  EXPECT_EQ(h.max(), Nanos{1} << 45);
}

TEST(LatencyHistogram, CopiesAndResets) {
  H h;
  for (int i = 0; i < 100; ++i)
    h.record(i * 1000);
  const H copy = h;
  EXPECT_EQ(copy.count(), 100u);
  EXPECT_EQ(copy.percentile(90), h.percentile(90));
  EXPECT_EQ(copy.max(), h.max());
  h.reset();
  EXPECT_EQ(h.count(), 0u);
  EXPECT_EQ(h.percentile(90), 0);
  EXPECT_EQ(copy.count(), 100u);
}

TEST(LatencyHistogram, RecordAndPercentileDoNotAllocate) {
  H h;
  Nanos v = 0;
  EXPECT_EQ(traverse::test::allocations_in_steady_state(10, 10000,
                                                        [&] {
                                                          h.record(v);
                                                          v = (v * 7 + 12345) % 10'000'000;
                                                          (void)h.percentile(99.9);
                                                        }),
            0u);
}

}  // namespace
}  // namespace traverse::rcs
