// Shared test helper: encode random physical values for every signal of every message of a DBC,
// decode them again and compare within one LSB (DESIGN.md section 5, the codec tested against
// the DBC). Header-only, test code only.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <random>

#include "drivers/vehicle/dbc.hpp"
#include "drivers/vehicle/signal_codec.hpp"

namespace traverse::drivers::vehicle::test {

// Physical range the signal can carry without clamping, inside its DBC limits when it has any.
inline void physical_range(const DbcSignal& s, double& low, double& high) {
  const double span = std::ldexp(1.0, s.length);
  double raw_low = s.is_signed ? -span / 2 : 0.0;
  double raw_high = s.is_signed ? span / 2 - 1 : span - 1;
  // Keep clear of the ends, where a 64-bit raw value is not exact in a double.
  const double margin = s.length > 50 ? span * 1e-6 : 0.0;
  raw_low += margin;
  raw_high -= margin;
  low = std::min(raw_low * s.factor, raw_high * s.factor) + s.offset;
  high = std::max(raw_low * s.factor, raw_high * s.factor) + s.offset;
  if (s.has_limits() && s.minimum <= s.maximum && s.minimum < high && s.maximum > low) {
    low = std::max(low, s.minimum);
    high = std::min(high, s.maximum);
  }
}

// Returns the number of signals checked.
inline int round_trip_every_message(const Dbc& dbc, int rounds, std::uint32_t seed) {
  std::mt19937 rng(seed);
  int checked = 0;
  for (const DbcMessage& m : dbc.messages()) {
    const auto signals = dbc.signals_of(m);
    for (int round = 0; round < rounds; ++round) {
      std::array<double, kMaxSignalsPerMessage> values{};
      for (std::size_t i = 0; i < signals.size(); ++i) {
        double low = 0;
        double high = 0;
        physical_range(signals[i], low, high);
        values[i] = std::uniform_real_distribution<double>(low, high)(rng);
      }
      if (m.multiplexor != kNoIndex) {
        // Choose a multiplexer value that some signal of the message uses.
        const DbcSignal& pick =
            signals[std::uniform_int_distribution<std::size_t>(0, signals.size() - 1)(rng)];
        const double selector = pick.mux == MuxRole::kMultiplexed ? pick.mux_value : 0.0;
        const DbcSignal& mux = signals[m.multiplexor];
        values[m.multiplexor] = selector * mux.factor + mux.offset;
      }
      std::array<std::uint8_t, 8> data{};
      EncodeReport report;
      EXPECT_EQ(encode(dbc, m, values, data, report), CodecError::kNone);
      EXPECT_EQ(report.clamped_to_limits, 0) << m.name.view();
      EXPECT_EQ(report.clamped_to_raw, 0) << m.name.view();
      std::array<DecodedSignal, kMaxSignalsPerMessage> out{};
      EXPECT_EQ(decode(dbc, m, data, m.dlc, out), CodecError::kNone);
      const std::uint64_t selector =
          m.multiplexor == kNoIndex ? 0 : extract_raw(signals[m.multiplexor], data);
      for (std::size_t i = 0; i < signals.size(); ++i) {
        const DbcSignal& s = signals[i];
        EXPECT_EQ(out[i].present, mux_selects(s, selector)) << s.name.view();
        if (!out[i].present)
          continue;
        const double tolerance = std::abs(s.factor) * 0.5000001 + std::abs(values[i]) * 1e-12;
        EXPECT_NEAR(out[i].physical, values[i], tolerance) << m.name.view() << "." << s.name.view();
        ++checked;
      }
    }
  }
  return checked;
}

}  // namespace traverse::drivers::vehicle::test
