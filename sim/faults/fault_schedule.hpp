// Which faults the real-time simulator injects, and when (issue 29 item 4: the fault matrix in
// hardware in the loop; docs/faults.md). A schedule is a list of windows "KIND@START:DURATION"
// in simulated mission seconds, read from traverse-sim's --fault options at start-up; the
// physics loop then only asks, for its step's time, which faults are active. The schedule knows
// nothing of links or sockets: traverse-sim (sim/realtime) decides what each fault does to the
// vehicle's links. Adding windows may allocate nothing either way (fixed capacity); active()
// is a scan of at most kMaxFaultWindows entries.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "firmware_like/rcs/time.hpp"

namespace traverse::sim {

enum class FaultKind : std::uint8_t {
  kCanSilence,        // the drive base stops sending (it still hears the commands)
  kCanBusOff,         // the link reports bus-off: nothing either way, then it recovers
  kGpsSilence,        // no NMEA at all on the GPS line
  kGpsJump,           // every reported position 20 m north of where it would be
  kImuGarbage,        // random bytes in place of the IMU's frames
  kCameraFrozenLeft,  // eye 0 (sp1_left) repeats its last pair with fresh stamps
  kCamerasLost,       // neither eye publishes
};
constexpr std::size_t kFaultKindCount = 7;
constexpr std::size_t kMaxFaultWindows = 32;
// The size of a gps-jump: north, in the course's local frame.
constexpr double kGpsJumpNorthM = 20.0;

// The command-line name ("can-silence", ...) and its one-line meaning for --help.
std::string_view fault_name(FaultKind kind);
std::string_view fault_meaning(FaultKind kind);
// False when `name` is no fault kind.
bool fault_kind_from_name(std::string_view name, FaultKind& kind);

// A set of kinds, as bits (bit i: FaultKind i).
class FaultSet {
 public:
  constexpr FaultSet() = default;
  constexpr bool has(FaultKind kind) const { return (bits_ & bit(kind)) != 0; }
  constexpr void add(FaultKind kind) { bits_ |= bit(kind); }
  constexpr bool empty() const { return bits_ == 0; }
  constexpr std::uint32_t bits() const { return bits_; }
  constexpr bool operator==(const FaultSet&) const = default;

 private:
  static constexpr std::uint32_t bit(FaultKind kind) { return 1u << static_cast<unsigned>(kind); }
  std::uint32_t bits_ = 0;
};

struct FaultWindow {
  FaultKind kind = FaultKind::kCanSilence;
  rcs::Nanos start = 0;     // simulated time the fault begins (inclusive)
  rcs::Nanos duration = 0;  // > 0; the fault ends at start + duration (exclusive)
  rcs::Nanos end() const { return start + duration; }
};

class FaultSchedule {
 public:
  // Start-up: parses one "KIND@START:DURATION" (seconds: START >= 0, DURATION > 0, both finite
  // and at most a day) and appends it. False with `error` saying what is wrong with the spec,
  // and the schedule unchanged. Windows of one kind may overlap: the fault is active while any
  // of them is.
  bool add(std::string_view spec, std::string& error);

  // The faults active at simulated time `now`.
  FaultSet active(rcs::Nanos now) const;
  bool active(FaultKind kind, rcs::Nanos now) const { return active(now).has(kind); }
  // Every kind that appears in the schedule at all (traverse-sim sets up only what it needs).
  FaultSet scheduled() const;

  std::size_t size() const { return count_; }
  bool empty() const { return count_ == 0; }
  const FaultWindow& window(std::size_t i) const { return windows_[i]; }

 private:
  std::array<FaultWindow, kMaxFaultWindows> windows_{};
  std::size_t count_ = 0;
};

}  // namespace traverse::sim
