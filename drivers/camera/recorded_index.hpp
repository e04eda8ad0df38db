// The index of a recorded stereo directory: `timestamps.txt`, one line per pair (docs/camera.md).
// DESIGN.md section 5: a frame source may be "recorded (a log or directory)". Parsed once at
// open(), so it may allocate; OpenCV-free, so the format is tested on every board.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "drivers/camera/frame_source.hpp"
#include "firmware_like/rcs/time.hpp"

namespace traverse::drivers::camera {

constexpr std::string_view kRecordedIndexName = "timestamps.txt";

struct RecordedPair {
  rcs::Nanos timestamp = 0;
  std::string left;  // paths as written in the index, relative to the directory
  std::string right;
  int line = 0;  // in the index, for messages
};

// "<seconds>[.<up to 9 digits>]" to exact nanoseconds (no floating point). False when malformed.
bool parse_timestamp(std::string_view text, rcs::Nanos& out);

// Parses index text; `source` names the file in errors. Timestamps must strictly increase and
// there must be at least one pair.
bool parse_recorded_index(std::string_view text, const std::string& source,
                          std::vector<RecordedPair>& out, OpenError& error);

// Reads <directory>/timestamps.txt and checks that every listed image is a regular file.
// `max_file_bytes` is the largest listed image, for the read buffer.
bool load_recorded_index(const std::string& directory, std::vector<RecordedPair>& out,
                         std::size_t& max_file_bytes, OpenError& error);

}  // namespace traverse::drivers::camera
