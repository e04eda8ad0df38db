// Fuzzes the recorded-frame index parser (drivers/camera/recorded_index; a recorded directory's
// timestamps.txt, docs/camera.md). Any text is either refused with a reason and the line it is
// about (0 only for "no pairs at all"), or gives at least one pair, with timestamps strictly
// increasing, names that are not empty, and lines in order inside the text; written back as an
// index, the pairs read back equal.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>
#include <string_view>
#include <vector>

#include "drivers/camera/recorded_index.hpp"
#include "tests/fuzz/fuzz_support.hpp"

namespace {

namespace camera = traverse::drivers::camera;
const std::string kSource = "timestamps.txt";

std::string timestamp_text(traverse::rcs::Nanos t) {
  char text[40];
  std::snprintf(text, sizeof text, "%lld.%09lld",
                static_cast<long long>(t / traverse::rcs::kNanosPerSecond),
                static_cast<long long>(t % traverse::rcs::kNanosPerSecond));
  return text;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  std::vector<camera::RecordedPair> pairs;
  camera::OpenError error;
  const int lines = 1 + static_cast<int>(std::count(text.begin(), text.end(), '\n'));
  if (!camera::parse_recorded_index(text, kSource, pairs, error)) {
    TRAVERSE_FUZZ_REQUIRE(!error.reason.empty() && error.source == kSource);
    TRAVERSE_FUZZ_REQUIRE(error.line >= 0 && error.line <= lines);
    TRAVERSE_FUZZ_REQUIRE(error.line > 0 || pairs.empty());
    return 0;
  }
  TRAVERSE_FUZZ_REQUIRE(!pairs.empty());
  std::string again;
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    const camera::RecordedPair& p = pairs[i];
    TRAVERSE_FUZZ_REQUIRE(p.timestamp >= 0 && !p.left.empty() && !p.right.empty());
    TRAVERSE_FUZZ_REQUIRE(p.line >= 1 && p.line <= lines);
    if (i > 0)
      TRAVERSE_FUZZ_REQUIRE(p.timestamp > pairs[i - 1].timestamp && p.line > pairs[i - 1].line);
    traverse::rcs::Nanos t = -1;
    TRAVERSE_FUZZ_REQUIRE(camera::parse_timestamp(timestamp_text(p.timestamp), t) &&
                          t == p.timestamp);
    again += timestamp_text(p.timestamp) + " " + p.left + " " + p.right + "\n";
  }
  std::vector<camera::RecordedPair> reread;
  TRAVERSE_FUZZ_REQUIRE(camera::parse_recorded_index(again, kSource, reread, error));
  TRAVERSE_FUZZ_REQUIRE(reread.size() == pairs.size());
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    TRAVERSE_FUZZ_REQUIRE(reread[i].timestamp == pairs[i].timestamp &&
                          reread[i].left == pairs[i].left && reread[i].right == pairs[i].right &&
                          reread[i].line == static_cast<int>(i) + 1);
  }
  return 0;
}
