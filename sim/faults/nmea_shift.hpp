// The gps-jump fault's work on the GPS line (docs/faults.md): NMEA 0183 bytes pass through
// sentence by sentence, and the position of every RMC, GGA and GLL sentence is moved by a fixed
// offset in the course's local frame (east, north metres), written back with as many decimals
// of arc minutes as it had and a new checksum, so the controller's parser accepts it as a real
// receiver's fix that jumped. Other sentences, and fix-less ones, pass unchanged. Fixed buffers:
// feed() allocates nothing and may run on traverse-sim's physics loop.
#pragma once

#include <array>
#include <cstddef>
#include <span>

#include "sim/course/geo_frame.hpp"

namespace traverse::sim {

// Room for one sentence: NMEA allows 82 characters; a longer line passes through untouched.
constexpr std::size_t kNmeaShiftLine = 128;

class NmeaPositionShifter {
 public:
  explicit NmeaPositionShifter(const GeoFrame& frame) : frame_(frame) {}

  // Offset applied from now on; (0, 0) passes positions unchanged (the bytes still go through
  // the rewrite, which gives the same text back).
  void set_offset(double east_m, double north_m) {
    east_m_ = east_m;
    north_m_ = north_m;
  }

  // Appends `in` and writes every complete line (through its "\n") to `out`, moved; returns the
  // bytes written. A partial line waits for the next call. `out` should hold at least
  // in.size() + kNmeaShiftLine bytes; lines that do not fit are dropped and counted.
  std::size_t feed(std::span<const char> in, std::span<char> out);

  std::size_t moved() const { return moved_; }  // sentences whose position was moved
  std::size_t dropped() const { return dropped_; }

 private:
  std::size_t emit_line(std::span<char> out, std::size_t at);

  GeoFrame frame_;
  double east_m_ = 0.0;
  double north_m_ = 0.0;
  std::array<char, kNmeaShiftLine> line_{};
  std::size_t length_ = 0;
  bool overlong_ = false;  // the current line outgrew line_: passed through raw
  std::size_t moved_ = 0;
  std::size_t dropped_ = 0;
};

// Moves the position in one sentence ("$..*HH", without the line end) in place into `out`;
// returns the new length, or 0 when the sentence has no position to move (then out is unused).
std::size_t shift_nmea_sentence(std::span<const char> sentence, const GeoFrame& frame,
                                double east_m, double north_m, std::span<char> out);

}  // namespace traverse::sim
