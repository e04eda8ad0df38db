// Records stereo frames as a recorded-source directory (DESIGN.md section 5: "recorded (a log or
// directory)"; format in docs/camera.md): left_NNNNNN.ppm and right_NNNNNN.ppm written with
// drivers/camera's write_pnm, and one timestamps.txt line per pair, so a simulated run replays
// through drivers::camera::RecordedSource. open() may allocate; record() does not (fixed name
// buffers, POSIX writes), so it can run every lockstep frame.
#pragma once

#include <cstdint>
#include <string>

#include "drivers/camera/frame.hpp"

namespace traverse::sim {

class FrameRecorder {
 public:
  FrameRecorder() = default;
  ~FrameRecorder();
  FrameRecorder(const FrameRecorder&) = delete;
  FrameRecorder& operator=(const FrameRecorder&) = delete;

  // Creates `directory` (one level) if needed and starts a new timestamps.txt in it.
  bool open(const std::string& directory, std::string& error);
  // Writes the pair and its index line. Timestamps must strictly increase (the index rule);
  // false (nothing written) otherwise, or when a write fails.
  bool record(const drivers::camera::StereoFrame& frame);
  void close();

  std::uint64_t pairs() const { return pairs_; }

 private:
  static constexpr std::size_t kPathMax = 1024;
  char directory_[kPathMax] = {};
  int index_fd_ = -1;
  std::uint64_t pairs_ = 0;
  bool have_last_ = false;
  std::int64_t last_timestamp_ = 0;
};

}  // namespace traverse::sim
