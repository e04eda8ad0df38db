// Error texts of the frame-source interface (frame_source.hpp).
#include "drivers/camera/frame_source.hpp"

#include <cstdarg>
#include <cstdio>

#include <cstdio>

namespace traverse::drivers::camera {

std::string OpenError::to_string() const {
  // Appends rather than operator+ chains: GCC 12 at -O3 gives a false -Wrestrict on those.
  std::string text = source;
  if (line > 0) {
    text.append(":");
    text.append(std::to_string(line));
  }
  text.append(": ");
  text.append(reason);
  return text;
}

void ReopenError::set(const char* source, const char* reason) {
  std::snprintf(text, sizeof text, "%s: %s", source, reason);
}

void ReopenError::set(const OpenError& error) {
  if (error.line > 0)
    std::snprintf(text, sizeof text, "%s:%d: %s", error.source.c_str(), error.line,
                  error.reason.c_str());
  else
    set(error.source.c_str(), error.reason.c_str());
}

bool FrameSource::reopen(ReopenError& error) {
  OpenError open_error;
  if (open(open_error))
    return true;
  error.set(open_error);
  return false;
}

const char* to_string(GrabError error) {
  switch (error) {
    case GrabError::kNone:
      return "none";
    case GrabError::kNotOpen:
      return "not open";
    case GrabError::kSlotMismatch:
      return "slot does not match the source format";
    case GrabError::kRead:
      return "read failed";
    case GrabError::kDecode:
      return "corrupt or truncated image";
    case GrabError::kSizeMismatch:
      return "image size differs from the configured size";
  }
  return "unknown";
}

bool refuse(char* reason, std::size_t bytes, const char* text_format, ...) {
  std::va_list values;
  va_start(values, text_format);
  std::vsnprintf(reason, bytes, text_format, values);
  va_end(values);
  return false;
}

}  // namespace traverse::drivers::camera
