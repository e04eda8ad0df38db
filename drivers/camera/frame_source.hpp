// The frame-source interface: live (V4L2), recorded (a directory) or the simulator all deliver
// stereo pairs the same way (DESIGN.md section 5, "Cameras"). OpenCV-free on purpose: nodes
// include this, and OpenCV stays inside the sources' .cpp files.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "drivers/camera/frame.hpp"

namespace traverse::drivers::camera {

// Why open() failed, for the operator: which device or file, which line of an index.
struct OpenError {
  std::string source;  // device path or file
  int line = 0;        // index line, 0 when not about a line
  std::string reason;
  std::string to_string() const;  // "source:line: reason" (line only when known)
};

// Why a reopen failed, in a fixed buffer: a capture thread reopens a lost source after start-up,
// where nothing may allocate (DESIGN.md section 3). The text is what OpenError::to_string() gives,
// "source: reason", truncated to the buffer.
struct ReopenError {
  static constexpr std::size_t kBytes = 320;
  char text[kBytes] = {};
  void set(const char* source, const char* reason);
  void set(const OpenError& error);
};

enum class GrabStatus : std::uint8_t {
  kFrame,  // `out` holds a new pair
  kNone,   // nothing new yet (live sources that would block)
  kEnd,    // a recording without loop has run out
  kError,  // this pair was dropped; the source carries on with the next one
};

enum class GrabError : std::uint8_t {
  kNone,
  kNotOpen,
  kSlotMismatch,  // `out` is not a slot of the source's format
  kRead,          // file unreadable or device grab failed
  kDecode,        // truncated or corrupt image
  kSizeMismatch,  // decoded image differs from the configured size
};
const char* to_string(GrabError error);

struct GrabResult {
  GrabStatus status = GrabStatus::kNone;
  GrabError error = GrabError::kNone;
};

struct FrameCounters {
  std::uint64_t frames = 0;         // pairs delivered
  std::uint64_t dropped = 0;        // pairs attempted but not delivered (every kError)
  std::uint64_t read_errors = 0;    // part of dropped
  std::uint64_t decode_errors = 0;  // part of dropped
  std::uint64_t size_errors = 0;    // part of dropped
};

// Formats why a source refuses (open, reopen) into a caller's fixed buffer and returns false,
// for `return refuse(reason, size, "...", ...)`: the reopen paths must not allocate.
bool refuse(char* reason, std::size_t bytes, const char* text_format, ...)
    __attribute__((format(printf, 3, 4)));

class FrameSource {
 public:
  virtual ~FrameSource() = default;

  // Start-up: takes every buffer the source needs, so grab() never has to. May allocate.
  virtual bool open(OpenError& error) = 0;
  // Cycle path: fills `out`, a slot of a FrameRing allocated with format().
  virtual GrabResult grab(StereoFrame& out) = 0;
  virtual void close() = 0;
  // After close(): opens the source again with the buffers and the format of the last successful
  // open(), and refuses (with the reason) a source that now delivers another format, since the
  // consumer's buffers are sized for it. The sources in drivers/camera allocate nothing here,
  // failures included; before any successful open() it is open() and may allocate. This default,
  // for sources that never lose their device, calls open().
  virtual bool reopen(ReopenError& error);

  virtual const ImageFormat& format() const = 0;
  virtual const FrameCounters& counters() const = 0;
};

}  // namespace traverse::drivers::camera
