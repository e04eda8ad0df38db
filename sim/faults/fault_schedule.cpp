#include "sim/faults/fault_schedule.hpp"

#include <charconv>
#include <cmath>

namespace traverse::sim {
namespace {

struct KindText {
  FaultKind kind;
  std::string_view name;
  std::string_view meaning;
};

constexpr std::array<KindText, kFaultKindCount> kKinds{{
    {FaultKind::kCanSilence, "can-silence",
     "the drive base sends nothing (it still obeys commands)"},
    {FaultKind::kCanBusOff, "can-busoff",
     "an error frame says bus-off; no frame either way; then restarted"},
    {FaultKind::kGpsSilence, "gps-silence", "no byte on the GPS line"},
    {FaultKind::kGpsJump, "gps-jump", "every GPS position 20 m north of the truth's fix"},
    {FaultKind::kImuGarbage, "imu-garbage", "random bytes on the IMU line in place of its frames"},
    {FaultKind::kCameraFrozenLeft, "camera-frozen-left",
     "eye 0 (sp1_left) repeats its last pair, freshly stamped"},
    {FaultKind::kCamerasLost, "cameras-lost", "neither eye publishes a pair"},
}};

constexpr double kMaxSeconds = 86400.0;

// A finite decimal number of seconds in [0, kMaxSeconds]; from_chars refuses "inf" and "nan"
// only in some spellings, so finiteness is checked after.
bool parse_seconds(std::string_view text, double& seconds) {
  if (text.empty())
    return false;
  const char* first = text.data();
  const char* last = text.data() + text.size();
  const auto [end, ec] = std::from_chars(first, last, seconds, std::chars_format::fixed);
  return ec == std::errc{} && end == last && std::isfinite(seconds) && seconds >= 0.0 &&
         seconds <= kMaxSeconds;
}

rcs::Nanos to_nanos(double seconds) {
  return static_cast<rcs::Nanos>(std::llround(seconds * 1e9));
}

}  // namespace

std::string_view fault_name(FaultKind kind) {
  return kKinds[static_cast<std::size_t>(kind)].name;
}

std::string_view fault_meaning(FaultKind kind) {
  return kKinds[static_cast<std::size_t>(kind)].meaning;
}

bool fault_kind_from_name(std::string_view name, FaultKind& kind) {
  for (const KindText& k : kKinds) {
    if (k.name == name) {
      kind = k.kind;
      return true;
    }
  }
  return false;
}

bool FaultSchedule::add(std::string_view spec, std::string& error) {
  std::string quoted = "'";
  quoted.append(spec.substr(0, 80));
  quoted.append(spec.size() > 80 ? "...'" : "'");
  const std::size_t at = spec.find('@');
  const std::size_t colon = spec.find(':', at == std::string_view::npos ? 0 : at);
  if (at == std::string_view::npos || colon == std::string_view::npos) {
    error = "--fault " + quoted + ": not KIND@START:DURATION (e.g. gps-silence@30:10)";
    return false;
  }
  FaultKind kind{};
  const std::string_view name = spec.substr(0, at);
  if (!fault_kind_from_name(name, kind)) {
    std::string kinds;
    for (const KindText& k : kKinds) {
      if (!kinds.empty())
        kinds.append(", ");
      kinds.append(k.name);
    }
    error = "--fault " + quoted + ": unknown kind '" + std::string(name.substr(0, 40)) +
            "' (one of " + kinds + ")";
    return false;
  }
  double start = 0.0;
  double duration = 0.0;
  if (!parse_seconds(spec.substr(at + 1, colon - at - 1), start)) {
    error = "--fault " + quoted + ": START is not a number of seconds in [0, 86400]";
    return false;
  }
  if (!parse_seconds(spec.substr(colon + 1), duration) || duration <= 0.0) {
    error = "--fault " + quoted + ": DURATION is not a number of seconds in (0, 86400]";
    return false;
  }
  if (count_ >= kMaxFaultWindows) {
    error = "--fault " + quoted + ": more than " + std::to_string(kMaxFaultWindows) + " faults";
    return false;
  }
  FaultWindow& w = windows_[count_];
  w.kind = kind;
  w.start = to_nanos(start);
  w.duration = to_nanos(duration);
  if (w.duration <= 0) {
    error = "--fault " + quoted + ": DURATION rounds to zero nanoseconds";
    return false;
  }
  ++count_;
  return true;
}

FaultSet FaultSchedule::active(rcs::Nanos now) const {
  FaultSet set;
  for (std::size_t i = 0; i < count_; ++i) {
    const FaultWindow& w = windows_[i];
    if (now >= w.start && now < w.end())
      set.add(w.kind);
  }
  return set;
}

FaultSet FaultSchedule::scheduled() const {
  FaultSet set;
  for (std::size_t i = 0; i < count_; ++i)
    set.add(windows_[i].kind);
  return set;
}

}  // namespace traverse::sim
