#include "tools/replay_command.hpp"

#include <poll.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <utility>

#include "drivers/camera/frame_source.hpp"
#include "drivers/udp/udp_socket.hpp"
#include "firmware_like/boards/controller_board.hpp"
#include "firmware_like/boards/vehicle/vehicle_file.hpp"
#include "firmware_like/msg/json_value.hpp"
#include "firmware_like/msg/known_types.hpp"
#include "firmware_like/msg/perception_messages.hpp"
#include "firmware_like/rcs/channel_config.hpp"
#include "firmware_like/rcs/channel_store.hpp"
#include "firmware_like/rcs/operator_key.hpp"
#include "firmware_like/record/mcap_reader.hpp"
#include "firmware_like/record/message_schema.hpp"
#include "firmware_like/record/replay_control.hpp"
#include "planning/operator/operator_gate.hpp"

namespace traverse::tools {
namespace {

namespace fs = std::filesystem;
using boards::ControllerBoard;
using boards::ControllerOptions;
using boards::VehicleLinks;

// The SP1 nodes by eye, as the board names them.
constexpr const char* kSp1Names[boards::kEyes] = {"sp1_left", "sp1_right"};

// SP1's cameras in a replay that stands in for SP1: open, and never a frame.
class NoFrames final : public drivers::camera::FrameSource {
 public:
  NoFrames(int width, int height) { format_.width = width, format_.height = height; }
  bool open(drivers::camera::OpenError&) override { return true; }
  drivers::camera::GrabResult grab(drivers::camera::StereoFrame&) override { return {}; }
  void close() override {}
  const drivers::camera::ImageFormat& format() const override { return format_; }
  const drivers::camera::FrameCounters& counters() const override { return counters_; }

 private:
  drivers::camera::ImageFormat format_;
  drivers::camera::FrameCounters counters_;
};

// SP1's cameras in a replay of a recording that holds every pair the eye grabbed
// (sp1_*.pair, msg::CameraPair): in each cycle the pair recorded in it (in lockstep its log time
// is the release of the SP1 cycle that grabbed it; in real time the recorder's next cycle, so the
// first SP1 cycle at or after it), kNone in a cycle that had none, kError where the source
// dropped one. So the replayed SP1 reads exactly what it read.
class RecordedPairs final : public drivers::camera::FrameSource {
 public:
  RecordedPairs(const record::McapRecording& recording, std::vector<std::size_t> messages,
                const drivers::camera::ImageFormat& format, const rcs::Nanos& now)
      : recording_(recording),
        messages_(std::move(messages)),
        format_(format),
        now_(now),
        pair_(std::make_unique<msg::CameraPair>()) {}
  bool open(drivers::camera::OpenError&) override { return true; }
  drivers::camera::GrabResult grab(drivers::camera::StereoFrame& out) override {
    namespace camera = drivers::camera;
    if (next_ >= messages_.size())
      return {};
    const record::McapMessage& m = recording_.messages[messages_[next_]];
    if (static_cast<rcs::Nanos>(m.log_time) > now_)
      return {};
    ++next_;
    const auto data = recording_.data(m);
    const std::size_t image = format_.bytes();
    const std::size_t used = offsetof(msg::CameraPair, pixels) + 2 * image;
    // The recording left the trailing zeros out: they are put back up to the two images.
    auto* bytes = reinterpret_cast<std::byte*>(pair_.get());
    std::memset(bytes, 0, used);
    std::memcpy(bytes, data.data(), std::min(data.size(), used));
    const msg::CameraPair& p = *pair_;
    if (p.dropped != 0) {
      ++counters_.dropped;
      return {camera::GrabStatus::kError, static_cast<camera::GrabError>(p.grab_error)};
    }
    if (p.width != format_.width || p.height != format_.height ||
        p.channels != camera::bytes_per_pixel(format_.format) ||
        !camera::copy_into(p.pixels, format_.stride(), p.width, p.height, format_.format,
                           out.left) ||
        !camera::copy_into(p.pixels + image, format_.stride(), p.width, p.height, format_.format,
                           out.right)) {
      ++counters_.dropped;
      ++counters_.size_errors;
      return {camera::GrabStatus::kError, camera::GrabError::kSizeMismatch};
    }
    out.timestamp = p.frame_stamp_ns;
    out.sequence = p.frame_sequence;
    ++counters_.frames;
    return {camera::GrabStatus::kFrame, camera::GrabError::kNone};
  }
  void close() override {}
  const drivers::camera::ImageFormat& format() const override { return format_; }
  const drivers::camera::FrameCounters& counters() const override { return counters_; }
  std::size_t fed() const { return next_; }

 private:
  const record::McapRecording& recording_;
  std::vector<std::size_t> messages_;  // the eye's pairs, in order
  std::size_t next_ = 0;
  drivers::camera::ImageFormat format_;
  const rcs::Nanos& now_;  // the release being run (set by the replay's first member of a group)
  std::unique_ptr<msg::CameraPair> pair_;
  drivers::camera::FrameCounters counters_;
};

// Whether one eye's SP1 can run on the recorded pairs: the eye's pair messages (in order) and
// their format when every pair it grabbed is there, else why not (in one line).
struct EyePairs {
  std::vector<std::size_t> messages;
  drivers::camera::ImageFormat format;
  std::string why_not;  // "": SP1 of this eye can be replayed
};

EyePairs eye_pairs(const record::McapRecording& recording, const record::McapMetadata& run,
                   const std::string& eye, const boards::EyeGeometry& geometry) {
  EyePairs out;
  const std::string topic = eye + ".pair";
  const record::McapChannel* channel = nullptr;
  for (const record::McapChannel& c : recording.channels)
    if (c.topic == topic)
      channel = &c;
  if (channel == nullptr) {
    out.why_not =
        "the recording holds no camera pairs (sp1_*.pair: recorded before they were, "
        "or left out of [record] channels)";
    return out;
  }
  const std::string* rectify = run.find("rectify");
  if (rectify == nullptr || *rectify != "pass-through") {
    out.why_not =
        "its pairs were rectified on the board with the eyes' calibration files, which "
        "the recording does not hold (traverse.run rectify: " +
        (rectify != nullptr ? *rectify : std::string("absent")) + ")";
    return out;
  }
  const std::string* period = run.find("pair_period_s");
  if (period == nullptr || std::atof(period->c_str()) != 0.0) {
    char text[128] = "an unknown rate (traverse.run has no pair_period_s)";
    if (period != nullptr)
      std::snprintf(text, sizeof(text), "at most one pair per %g s (pair_period_s)",
                    std::atof(period->c_str()));
    out.why_not = std::string("the recording holds ") + text + ", not every pair SP1 grabbed";
    return out;
  }
  // Only the fields before the pixels are read (the message is too large for the stack).
  const auto pair = std::make_unique<msg::CameraPair>();
  const msg::CameraPair& header = *pair;
  constexpr std::size_t kHeader = offsetof(msg::CameraPair, pixels);
  auto* bytes = reinterpret_cast<std::byte*>(pair.get());
  for (std::size_t i = 0; i < recording.messages.size(); ++i) {
    const record::McapMessage& m = recording.messages[i];
    if (m.channel != channel->id)
      continue;
    const auto data = recording.data(m);
    std::memset(bytes, 0, kHeader);
    std::memcpy(bytes, data.data(), std::min(data.size(), kHeader));
    if (header.pair_number != out.messages.size() + 1) {
      out.why_not = "pair " + std::to_string(out.messages.size() + 1) + " of " + topic +
                    " is not in the recording (dropped or missed by the recorder)";
      return out;
    }
    if (header.dropped == 0 && out.format.width == 0) {
      out.format.width = header.width;
      out.format.height = header.height;
      out.format.format = header.channels == 1 ? drivers::camera::PixelFormat::kGrey8
                                               : drivers::camera::PixelFormat::kBgr8;
      if (header.width != geometry.width || header.height != geometry.height ||
          (header.channels != 1 && header.channels != 3)) {
        out.why_not = topic + " holds " + std::to_string(header.width) + " x " +
                      std::to_string(header.height) + " x " + std::to_string(header.channels) +
                      " pairs, the eye is " + std::to_string(geometry.width) + " x " +
                      std::to_string(geometry.height);
        return out;
      }
    }
    out.messages.push_back(i);
  }
  if (out.format.width == 0) {
    // No pair at all: a SP1 that never grabbed one reads nothing in the replay either.
    out.format.width = geometry.width;
    out.format.height = geometry.height;
  }
  return out;
}

// One recorded channel as replay uses it.
struct Track {
  std::uint16_t mcap_id = 0;
  std::string topic;
  std::string writer;  // the node that wrote it when recorded
  rcs::ChannelCore* core = nullptr;
  const record::RecordedType* type = nullptr;
  std::vector<std::size_t> messages;  // indices into the recording, in order
  std::size_t next = 0;               // the next to feed, or to compare with
  std::uint64_t cursor = 0;           // --check: our read position in the replayed channel
  std::uint64_t compared = 0;
  // The recorder kept only some of the channel's messages (camera images, one per
  // image_period_s): a replayed message is compared only with one recorded in its cycle.
  bool thinned = false;
};

struct Difference {
  bool found = false;
  std::string text;
};

// "cells[123]" or "points[5].z_m" for the byte at `at` of a struct laid out as `rows`.
bool field_at(std::span<const msg::FieldInfo> rows, std::size_t at, std::string& path,
              msg::FieldInfo& element) {
  for (const msg::FieldInfo& f : rows) {
    if (at < f.offset || at >= f.offset + f.size)
      continue;
    const std::size_t stride = f.size / f.count;
    const std::size_t index = (at - f.offset) / stride;
    path += f.name;
    if (f.count > 1 && f.kind != msg::FieldKind::kChar) {
      // Appended piece by piece: GCC 12's -Wrestrict misreads "[" + std::string here.
      path += '[';
      path += std::to_string(index);
      path += ']';
    }
    element = f;
    if (f.kind != msg::FieldKind::kChar) {
      element.offset = static_cast<std::uint32_t>(f.offset + index * stride);
      element.size = static_cast<std::uint32_t>(stride);
      element.count = 1;
    }
    if (f.kind == msg::FieldKind::kStruct) {
      path += ".";
      msg::FieldInfo inner;
      if (field_at(f.struct_fields, (at - f.offset) % stride, path, inner)) {
        inner.offset += element.offset;
        element = inner;
      }
    }
    return true;
  }
  return false;
}

// Fields whose values are measured time, not computed: they differ between any two runs.
bool measured(const record::RecordedType& type, const std::string& path) {
  if (std::string_view(type.type_name) == "ExecutiveTiming")
    return true;
  if (std::string_view(type.type_name) == "NodeStatus")
    return path.starts_with("cycle_") || path == "deadline_misses";
  return false;
}

std::string value_of(const msg::FieldInfo& f, std::span<const std::byte> message) {
  std::string json;
  msg::append_json_value(json, std::span<const msg::FieldInfo>(&f, 1), message);
  const std::size_t colon = json.find(':');
  return colon == std::string::npos ? json : json.substr(colon + 1, json.size() - colon - 2);
}

// The stand-in for a node, or the feeder of channels no node wrote: writes each recorded
// message of its tracks whose log time has come.
class Feeder final : public rcs::Periodic {
 public:
  Feeder(std::string name, const record::McapRecording& recording)
      : name_(std::move(name)), recording_(recording) {}
  const char* name() const override { return name_.c_str(); }
  void add(Track& track) { tracks_.push_back(&track); }
  bool empty() const { return tracks_.empty(); }
  // The release being run, for the recorded cameras (set first in every group).
  void tell_time(rcs::Nanos* now) { now_ = now; }
  void run_cycle(const rcs::CycleContext& context) override {
    if (now_ != nullptr)
      *now_ = context.now;
    for (Track* t : tracks_) {
      while (t->next < t->messages.size()) {
        const record::McapMessage& m = recording_.messages[t->messages[t->next]];
        if (static_cast<rcs::Nanos>(m.log_time) > context.now)
          break;
        buffer_.assign(t->core->message_size(), std::byte{0});
        const auto data = recording_.data(m);
        std::memcpy(buffer_.data(), data.data(), std::min(data.size(), buffer_.size()));
        t->core->write(buffer_.data());
        ++t->next;
      }
    }
  }

 private:
  std::string name_;
  const record::McapRecording& recording_;
  std::vector<Track*> tracks_;
  std::vector<std::byte> buffer_;
  rcs::Nanos* now_ = nullptr;
};

// Last in every group: reads what the replayed nodes wrote and compares it with the recording.
class Checker final : public rcs::Periodic {
 public:
  Checker(const record::McapRecording& recording, rcs::Nanos from)
      : recording_(recording), from_(from) {}
  const char* name() const override { return "replay-check"; }
  void add(Track& track) {
    track.cursor = track.core->first_generation();
    tracks_.push_back(&track);
    scratch_.resize(std::max(scratch_.size(), track.core->scratch_words()));
  }
  const Difference& first() const { return first_; }
  std::uint64_t compared() const { return compared_; }
  // Messages compared per writer (node), in the order the writers first came.
  const std::vector<std::pair<std::string, std::uint64_t>>& compared_by_writer() const {
    return by_writer_;
  }
  void run_cycle(const rcs::CycleContext& context) override {
    for (Track* t : tracks_) {
      for (;;) {
        replayed_.assign(t->core->message_size(), std::byte{0});
        const rcs::ReadResult r = t->core->read(t->cursor, replayed_.data(), scratch_.data());
        if (!r.is_new())
          break;
        if (t->thinned && !recorded_in(*t, context.now))
          continue;  // the recorder left this one out: nothing to compare it with
        compare(*t, context.now);
        ++t->next;
      }
    }
  }
  // After the run: a replayed channel that wrote fewer messages than recorded.
  void finish(rcs::Nanos end) {
    for (Track* t : tracks_) {
      if (first_.found || t->next >= t->messages.size())
        continue;
      const record::McapMessage& m = recording_.messages[t->messages[t->next]];
      if (static_cast<rcs::Nanos>(m.log_time) < from_ || static_cast<rcs::Nanos>(m.log_time) >= end)
        continue;
      report(static_cast<rcs::Nanos>(m.log_time), *t,
             "recorded message " + std::to_string(t->next) + " was never written in the replay");
    }
  }

 private:
  void report(rcs::Nanos t, const Track& track, const std::string& what) {
    if (first_.found)
      return;
    first_.found = true;
    char when[64];
    std::snprintf(when, sizeof(when), "t %.3f s", static_cast<double>(t) * 1e-9);
    first_.text = std::string(when) + ", channel " + track.topic + " (" +
                  (track.type ? track.type->type_name : "?") + ", written by " + track.writer +
                  "): " + what;
  }

  // A thinned track: whether a message was recorded in this cycle (one recorded in an earlier
  // cycle that the replay never wrote is compared, and reported, as a difference).
  bool recorded_in(const Track& t, rcs::Nanos now) const {
    return t.next < t.messages.size() &&
           static_cast<rcs::Nanos>(recording_.messages[t.messages[t.next]].log_time) <= now;
  }

  void compare(Track& t, rcs::Nanos now) {
    if (now < from_)
      return;
    ++compared_;
    auto counted = std::find_if(by_writer_.begin(), by_writer_.end(),
                                [&](const auto& w) { return w.first == t.writer; });
    if (counted == by_writer_.end())
      counted = by_writer_.emplace(by_writer_.end(), t.writer, 0);
    ++counted->second;
    if (t.next >= t.messages.size()) {
      report(now, t,
             "the replay wrote message " + std::to_string(t.next) + ", the recording has only " +
                 std::to_string(t.messages.size()));
      return;
    }
    const record::McapMessage& m = recording_.messages[t.messages[t.next]];
    if (static_cast<rcs::Nanos>(m.log_time) != now) {
      char text[160];
      std::snprintf(text, sizeof(text), "message %zu written at %.3f s, recorded at %.3f s", t.next,
                    static_cast<double>(now) * 1e-9, static_cast<double>(m.log_time) * 1e-9);
      report(now, t, text);
      return;
    }
    recorded_.assign(replayed_.size(), std::byte{0});
    const auto data = recording_.data(m);
    std::memcpy(recorded_.data(), data.data(), std::min(data.size(), recorded_.size()));
    for (std::size_t i = 0; i < replayed_.size(); ++i) {
      if (replayed_[i] == recorded_[i])
        continue;
      std::string path;
      msg::FieldInfo f{};
      if (t.type == nullptr || !field_at(t.type->fields, i, path, f)) {
        report(now, t, "byte " + std::to_string(i) + " of message " + std::to_string(t.next));
        return;
      }
      if (measured(*t.type, path)) {
        i = f.offset + f.size - 1;  // the rest of this field is measured too
        continue;
      }
      report(now, t,
             "message " + std::to_string(t.next) + ", field " + path + ": recorded " +
                 value_of(f, recorded_) + ", replayed " + value_of(f, replayed_));
      return;
    }
  }

  const record::McapRecording& recording_;
  rcs::Nanos from_;
  std::vector<Track*> tracks_;
  std::vector<std::uintptr_t> scratch_;
  std::vector<std::byte> replayed_, recorded_;
  Difference first_;
  std::uint64_t compared_ = 0;
  std::vector<std::pair<std::string, std::uint64_t>> by_writer_;
};

bool parse_eye(const std::string& text, boards::EyeGeometry& g) {
  return std::sscanf(text.c_str(), "%d %d %lf %lf %lf %lf %lf %lf %lf %lf %lf %lf", &g.width,
                     &g.height, &g.camera.focal_px, &g.camera.cx, &g.camera.cy,
                     &g.camera.baseline_m, &g.mount.x_m, &g.mount.y_m, &g.mount.z_m,
                     &g.mount.roll_rad, &g.mount.pitch_rad, &g.mount.yaw_rad) == 12;
}

// What to do next while stepping: from Enter ("" one release, "t T" run to T, "c" on to the
// end, "q" quit) or from the operator station's write to replay.control.
struct Pace {
  enum class Kind { kNone, kStep, kRunTo, kToEnd, kQuit } kind = Kind::kNone;
  std::uint64_t steps = 0;
  rcs::Nanos run_to = 0;
};

Pace pace_of_line(const std::string& line) {
  Pace p;
  if (line == "q") {
    p.kind = Pace::Kind::kQuit;
  } else if (line == "c") {
    p.kind = Pace::Kind::kToEnd;
  } else if (double t = 0.0; std::sscanf(line.c_str(), "t %lf", &t) == 1 && std::isfinite(t)) {
    p.kind = Pace::Kind::kRunTo;
    p.run_to = static_cast<rcs::Nanos>(std::llround(t * 1e9));
  } else {
    p.kind = Pace::Kind::kStep;
    p.steps = 1;
  }
  return p;
}

rcs::Nanos monotonic_now() {
  timespec ts{};
  ::clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<rcs::Nanos>(ts.tv_sec) * rcs::kNanosPerSecond + ts.tv_nsec;
}

// The terminal's lines. The process's own standard input is read from its descriptor, so it
// can be waited on beside the station's socket (std::cin's buffer would hide lines from
// poll()); any other stream (a test's) is read as it is, and its end is the end of input.
class LineInput {
 public:
  explicit LineInput(std::istream& in) : in_(in), fd_(&in == &std::cin ? STDIN_FILENO : -1) {}
  bool closed() const { return closed_; }
  // The descriptor to wait on, -1 when there is none (closed, or a stream without one).
  int fd() const { return closed_ ? -1 : fd_; }
  // A whole line when there is one now; never blocks on the descriptor.
  bool next(std::string& line) {
    if (closed_)
      return false;
    if (fd_ < 0) {
      if (std::getline(in_, line))
        return true;
      closed_ = true;
      return false;
    }
    for (;;) {
      if (const std::size_t nl = buffer_.find('\n'); nl != std::string::npos) {
        line = buffer_.substr(0, nl);
        buffer_.erase(0, nl + 1);
        return true;
      }
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, 0) <= 0)
        return false;
      char chunk[256];
      const ssize_t n = ::read(fd_, chunk, sizeof(chunk));
      if (n <= 0) {
        closed_ = true;
        if (buffer_.empty())
          return false;
        line.swap(buffer_);  // a last line without its newline
        buffer_.clear();
        return true;
      }
      buffer_.append(chunk, static_cast<std::size_t>(n));
    }
  }

 private:
  std::istream& in_;
  int fd_;
  std::string buffer_;
  bool closed_ = false;
};

// The operator station's way to step a replay: datagrams at the vehicle file's [operator]
// listen address, judged by the vehicle's own gate (planning/operator: the key, the counter,
// control) with one writable buffer, replay.control. The lease is long: a replay has no
// wheels to protect, and an operator stepping through a run thinks between steps.
class StationLink {
 public:
  static constexpr double kLeaseS = 24.0 * 3600.0;

  bool open(const std::string& vehicle_file, boards::VehicleFile& file, std::string& error) {
    rcs::ConfigError config_error;
    if (!boards::load_vehicle_file(vehicle_file, file, config_error)) {
      error = config_error.to_string();
      return false;
    }
    if (!file.operator_link.present || file.operator_link.key_file.empty()) {
      error = vehicle_file + ": no [operator] listen and key_file to take the station's steps by";
      return false;
    }
    rcs::WireKey key;
    if (!rcs::load_operator_key(file.operator_link.key_file, key, config_error)) {
      error = config_error.to_string();
      return false;
    }
    planning::operator_link::GateConfig config;
    config.control_lease_s = kLeaseS;
    gate_ = std::make_unique<planning::operator_link::OperatorGate>(key, config,
                                                                    boards::known_message_types());
    gate_->add_channel(record::kReplayControlChannel, record::ReplayControl::kTypeId,
                       msg::fields<record::ReplayControl>(), /*writable=*/true);
    const drivers::udp::UdpOpenResult opened = socket_.open(file.operator_link.listen);
    if (!opened.ok()) {
      error = "operator listen " + file.operator_link.listen + ": " +
              drivers::udp::to_string(opened.error) +
              (opened.errno_value != 0 ? std::string(" (") + std::strerror(opened.errno_value) + ")"
                                       : "");
      return false;
    }
    listen_ = file.operator_link.listen;
    return true;
  }
  bool is_open() const { return socket_.is_open(); }
  int fd() const { return socket_.fd(); }
  const std::string& listen() const { return listen_; }

  // Every datagram waiting, up to the first that asks for something (the rest stay queued in
  // the socket, in order). Refusals and other verbs are counted and said on `out`.
  Pace receive(std::ostream& out) {
    Pace pace;
    while (pace.kind == Pace::Kind::kNone) {
      const drivers::udp::UdpIoResult got = socket_.receive(datagram_);
      if (got.status != drivers::udp::UdpStatus::kOk)
        break;
      const planning::operator_link::GateVerdict v =
          gate_->check(std::span(datagram_.data(), got.bytes), monotonic_now());
      if (!v.accepted()) {
        ++refused_;
        last_refusal_ = v.refusal;
        out << "station: command refused (" << msg::to_string(v.refusal) << ")\n" << std::flush;
        continue;
      }
      if (v.command.verb != msg::OperatorVerb::kWriteBuffer || v.field == nullptr) {
        // take_control and the like: the gate's own state; nothing to run.
        out << "station: " << msg::to_string(v.command.verb) << " (operator "
            << v.command.operator_id << ")\n"
            << std::flush;
        continue;
      }
      const std::string_view field = v.field->name;
      const double value = v.command.value;
      if (field == "step" && value >= 1.0) {
        pace.kind = Pace::Kind::kStep;
        pace.steps = static_cast<std::uint64_t>(value);
      } else if (field == "run_to_s") {
        pace.kind = Pace::Kind::kRunTo;
        pace.run_to = static_cast<rcs::Nanos>(std::llround(value * 1e9));
      } else if (field == "to_end" && value >= 1.0) {
        pace.kind = Pace::Kind::kToEnd;
      } else {
        continue;  // step 0, to_end 0: nothing asked
      }
      ++obeyed_;
      out << "station: " << field << " " << value << "\n" << std::flush;
    }
    return pace;
  }

  void fill(record::ReplayState& state) const {
    state.commands_obeyed = obeyed_;
    state.commands_refused = refused_;
    state.holder_id = gate_ ? gate_->holder() : 0;
    state.last_refusal = static_cast<std::uint8_t>(last_refusal_);
  }

 private:
  std::unique_ptr<planning::operator_link::OperatorGate> gate_;
  drivers::udp::UdpSocket socket_;
  std::array<std::byte, 2048> datagram_{};
  std::string listen_;
  std::uint64_t obeyed_ = 0, refused_ = 0;
  msg::OperatorRefusal last_refusal_ = msg::OperatorRefusal::kNone;
};

// "replay.state" in shared memory beside the replay's channels, for the operator station.
class StatePublisher {
 public:
  bool open(const std::string& instance, std::string& error) {
    rcs::ChannelSpec spec;
    spec.name = record::kReplayStateChannel;
    spec.type_name = record::ReplayState::kTypeName;
    spec.type_id = record::ReplayState::kTypeId;
    spec.message_size = sizeof(record::ReplayState);
    spec.storage = rcs::ChannelStorage::kShm;
    spec.endpoint = rcs::shared_channel_endpoint(spec.name, instance);
    rcs::ChannelPlacement placement;
    placement.source_file = "traverse replay";
    placement.channels.push_back(spec);
    if (!store_.init(placement, rcs::ShmRole::kCreate, &error))
      return false;
    core_ = store_.find(spec.name);
    return core_ != nullptr;
  }
  void write(const record::ReplayState& state) {
    if (core_ != nullptr)
      core_->write(&state);
  }

 private:
  rcs::ChannelStore store_;
  rcs::ChannelCore* core_ = nullptr;
};

// Waits for the next thing to do: a line on the terminal or a command from the station.
Pace wait_for_pace(LineInput& input, StationLink& link, std::ostream& out) {
  for (;;) {
    std::string line;
    if (input.next(line))
      return pace_of_line(line);
    if (link.is_open()) {
      if (Pace p = link.receive(out); p.kind != Pace::Kind::kNone)
        return p;
    } else if (input.closed()) {
      return Pace{Pace::Kind::kQuit, 0, 0};
    }
    std::array<pollfd, 2> fds{};
    nfds_t n = 0;
    if (input.fd() >= 0)
      fds[n++] = pollfd{input.fd(), POLLIN, 0};
    if (link.is_open())
      fds[n++] = pollfd{link.fd(), POLLIN, 0};
    if (n == 0)
      continue;  // a stream without a descriptor: next() says whether it has more
    ::poll(fds.data(), n, -1);
  }
}

}  // namespace

const std::vector<std::string>& replayable_nodes() {
  static const std::vector<std::string> kNodes = {"spc", "wm1",     "follower",  "sp2",
                                                  "wm2", "planner", "supervisor"};
  return kNodes;
}

int run_replay_command(const ReplayOptions& options, std::istream& in, std::ostream& out,
                       std::ostream& err) {
  record::McapRecording recording;
  if (!record::read_mcap_file(options.file, recording)) {
    if (recording.messages.empty()) {
      err << "error: " << recording.problem << "\n";
      return 1;
    }
    err << "warning: " << recording.problem << "; replaying the " << recording.messages.size()
        << " messages before it\n";
  }
  const record::McapMetadata* run = recording.find_metadata("traverse.run");
  if (run == nullptr || run->find("goal_toml") == nullptr || run->find("config_dir") == nullptr) {
    err << "error: " << options.file
        << ": no traverse.run metadata (replay needs a recording of `traverse run --record`, "
           "or of traverse-vehicle's [record] from this build on)\n";
    return 1;
  }
  // A recording of the vehicle image (real time): its log times are the recorder's own cycles,
  // up to a period after the writes, and which message each node read in a cycle is not in it.
  // Its inputs can be fed at those times, approximately; compared, they would differ for want
  // of what was read, not for any fault of the nodes: --check is refused and says so.
  const std::string* recorder = run->find("recorder");
  const bool real_time = recorder != nullptr && recorder->starts_with("traverse-vehicle");
  if (real_time && options.check) {
    err << "error: " << options.file << ": a recording of " << *recorder
        << ": --check needs what each node read in each cycle (the generation of every channel "
           "it read, and when each message was written), which this recording lacks: its log "
           "times are the recorder's own cycles, not the writes (traverse.run read_generations: "
        << (run->find("read_generations") ? *run->find("read_generations") : "absent")
        << "); without --check it replays approximately (each input at its log time)\n";
    return 1;
  }
  // SP1 reads cameras: it runs again only on a recording of every pair it grabbed.
  std::array<boards::EyeGeometry, boards::kEyes> eyes;
  std::array<EyePairs, boards::kEyes> pairs;
  std::vector<std::string> replayable = replayable_nodes();
  for (std::size_t eye = 0; eye < boards::kEyes; ++eye) {
    const std::string* text = run->find("eye" + std::to_string(eye));
    if (text == nullptr || !parse_eye(*text, eyes[eye])) {
      err << "error: " << options.file << ": no eye" << eye << " geometry in traverse.run\n";
      return 1;
    }
    pairs[eye] = eye_pairs(recording, *run, kSp1Names[eye], eyes[eye]);
    if (pairs[eye].why_not.empty())
      replayable.push_back(kSp1Names[eye]);
  }
  std::vector<std::string> nodes = options.nodes.empty() ? replayable : options.nodes;
  for (const std::string& n : nodes) {
    if (std::find(replayable.begin(), replayable.end(), n) != replayable.end())
      continue;
    const auto eye = std::find(std::begin(kSp1Names), std::end(kSp1Names), n);
    if (eye != std::end(kSp1Names)) {
      err << "error: --nodes: " << n << " cannot be replayed: "
          << pairs[static_cast<std::size_t>(eye - std::begin(kSp1Names))].why_not << "\n";
      return 1;
    }
    err << "error: --nodes: " << n << " cannot be replayed (it reads devices, not channels; "
        << "replayable:";
    for (const std::string& r : replayable)
      err << " " << r;
    err << ")\n";
    return 1;
  }

  // The operator station's steps: by the vehicle file's [operator] table, its instance too.
  StationLink link;
  std::string share = options.share;
  if (!options.vehicle.empty()) {
    if (!options.step) {
      err << "error: --vehicle takes steps from the operator station: it needs --step\n";
      return 1;
    }
    boards::VehicleFile vehicle;
    std::string why;
    if (!link.open(options.vehicle, vehicle, why)) {
      err << "error: --vehicle: " << why << "\n";
      return 1;
    }
    if (share.empty())
      share = vehicle.share_instance;
    if (share.empty()) {
      err << "error: --vehicle: " << options.vehicle
          << " names no [ocu] instance; give --share INSTANCE\n";
      return 1;
    }
  }

  // The folder the replay's goal and state live in.
  const fs::path scratch =
      fs::temp_directory_path() /
      ("traverse-replay-" + std::to_string(static_cast<long long>(::getpid())));
  std::error_code ec;
  fs::remove_all(scratch, ec);
  fs::create_directories(scratch / "state", ec);
  struct Cleanup {
    fs::path path;
    ~Cleanup() {
      std::error_code ignored;
      fs::remove_all(path, ignored);
    }
  } cleanup{scratch};
  const std::string goal_file =
      run->find("goal_toml")->empty() ? std::string() : (scratch / "goal.toml").string();
  if (!goal_file.empty())
    std::ofstream(goal_file) << *run->find("goal_toml");

  ControllerOptions controller;
  controller.config_dir = options.config.empty() ? *run->find("config_dir") : options.config;
  if (const std::string* rg = run->find("rate_groups"); rg != nullptr && !rg->empty())
    controller.rate_groups = *rg;
  controller.goal_file = goal_file;
  const auto flag = [&](const char* key) {
    const std::string* v = run->find(key);
    return v == nullptr || *v == "true";
  };
  controller.learning.stereo = flag("stereo");
  controller.learning.colour = flag("colour");
  controller.learning.terrain = flag("terrain");
  controller.learning.state_dir =
      options.state.empty() ? (scratch / "state").string() : options.state;
  controller.share_channels = !share.empty();
  controller.share_instance = share;

  VehicleLinks links;
  int can[2] = {-1, -1};
  if (::socketpair(AF_UNIX, SOCK_SEQPACKET | SOCK_CLOEXEC, 0, can) != 0) {
    err << "error: socketpair: " << std::strerror(errno) << "\n";
    return 1;
  }
  int gps[2] = {-1, -1}, imu[2] = {-1, -1};
  if (::pipe(gps) != 0 || ::pipe(imu) != 0) {
    err << "error: pipe: " << std::strerror(errno) << "\n";
    return 1;
  }
  links.can_fd = can[0];
  links.gps_fd = gps[0];
  links.imu_fd = imu[0];
  const auto replayed = [&](const std::string& node) {
    return std::find(nodes.begin(), nodes.end(), node) != nodes.end();
  };
  // A replayed SP1 grabs the recorded pair of the release being run: the feeder, first in every
  // group, says which.
  rcs::Nanos release_now = 0;
  std::array<std::unique_ptr<drivers::camera::FrameSource>, boards::kEyes> cameras;
  std::array<RecordedPairs*, boards::kEyes> recorded_cameras{};
  for (std::size_t eye = 0; eye < boards::kEyes; ++eye) {
    links.eyes[eye] = eyes[eye];
    if (replayed(kSp1Names[eye])) {
      auto source = std::make_unique<RecordedPairs>(recording, pairs[eye].messages,
                                                    pairs[eye].format, release_now);
      recorded_cameras[eye] = source.get();
      cameras[eye] = std::move(source);
    } else {
      cameras[eye] = std::make_unique<NoFrames>(eyes[eye].width, eyes[eye].height);
    }
    links.cameras[eye] = cameras[eye].get();
  }

  // The tracks, bound to the board's channels once it exists; the stand-ins by node name.
  std::vector<Track> tracks(recording.channels.size());
  std::map<std::string, std::unique_ptr<Feeder>> stand_ins;
  Feeder feeder("replay-feed", recording);
  feeder.tell_time(&release_now);
  // The recorded clock's zero: a lockstep run starts at 0; the vehicle image's clock is
  // CLOCK_MONOTONIC, so its replay starts at its first message (whole milliseconds, so the rate
  // groups' releases fall as in lockstep). --from, --to and the times printed count from it.
  rcs::Nanos origin = 0;
  if (real_time && !recording.messages.empty()) {
    std::uint64_t first = recording.messages.front().log_time;
    for (const record::McapMessage& m : recording.messages)
      first = std::min(first, m.log_time);
    origin = static_cast<rcs::Nanos>(first) / rcs::kNanosPerMilli * rcs::kNanosPerMilli;
  }
  const rcs::Nanos from = origin + static_cast<rcs::Nanos>(std::llround(options.from_s * 1e9));
  // The recorder kept camera images at most one per image_period_s (1 s before the recordings
  // said so).
  const std::string* image_period_text = run->find("image_period_s");
  const double image_period_s =
      image_period_text != nullptr ? std::atof(image_period_text->c_str()) : 1.0;
  Checker checker(recording, from);
  for (std::size_t i = 0; i < recording.channels.size(); ++i) {
    const record::McapChannel& c = recording.channels[i];
    Track& t = tracks[i];
    t.mcap_id = c.id;
    t.topic = c.topic;
    for (const auto& [k, v] : c.metadata)
      if (k == "writer")
        t.writer = v;
  }
  for (std::size_t m = 0; m < recording.messages.size(); ++m) {
    for (Track& t : tracks)
      if (t.mcap_id == recording.messages[m].channel) {
        t.messages.push_back(m);
        break;
      }
  }
  controller.replay.nodes = nodes;
  controller.replay.stand_in = [&](const std::string& node) -> rcs::Periodic* {
    auto& s = stand_ins[node];
    if (!s)
      s = std::make_unique<Feeder>(node + "-recorded", recording);
    return s.get();
  };
  controller.replay.before_group = &feeder;
  controller.replay.after_group = &checker;

  auto board = std::make_unique<ControllerBoard>();
  std::string error;
  if (!board->init(controller, links, error)) {
    err << "error: " << error << "\n";
    return 1;
  }
  rcs::ChannelStore& store = board->store();
  rcs::Nanos last = 0;
  for (Track& t : tracks) {
    t.core = store.find(t.topic);
    if (t.core == nullptr) {
      err << "warning: " << t.topic << ": no such channel in " << controller.config_dir
          << "; not replayed\n";
      continue;
    }
    t.type = record::find_recorded_type(t.core->type_id());
    if (!t.messages.empty())
      last =
          std::max(last, static_cast<rcs::Nanos>(recording.messages[t.messages.back()].log_time));
    // The operator's commands (command_start in the recorded run) are an input, whoever the
    // store names as their writer.
    if (t.core == board->operator_command_channel())
      t.writer = "operator";
    // A replayed SP1's recorded pairs are its cameras (RecordedPairs), not an output: the
    // replay's SP1 writes none, as no recorder records it.
    if (t.core->type_id() == msg::CameraPair::kTypeId && replayed(t.writer))
      continue;
    t.thinned = t.core->type_id() == msg::CameraImage::kTypeId && image_period_s > 0.0;
    if (replayed(t.writer)) {
      if (options.check)
        checker.add(t);
    } else if (stand_ins.count(t.writer) != 0) {
      stand_ins[t.writer]->add(t);
    } else {
      feeder.add(t);  // the operator's commands and any channel no node of the table writes
    }
  }
  const rcs::Nanos end = options.to_s >= 0.0
                             ? origin + static_cast<rcs::Nanos>(std::llround(options.to_s * 1e9))
                             : last + 1;

  out << "replaying " << options.file << " (" << recording.messages.size() << " messages, "
      << std::fixed;
  out.precision(1);
  out << static_cast<double>(last - origin) * 1e-9 << " s): nodes";
  for (const std::string& n : nodes)
    out << " " << n;
  out << "; config " << controller.config_dir << "\n";
  // The eyes SP1 runs on the recorded pairs, and why the others are stood in for (one line when
  // both are, for one reason).
  for (std::size_t eye = 0; eye < boards::kEyes; ++eye) {
    if (replayed(kSp1Names[eye])) {
      out << kSp1Names[eye] << ": on its " << pairs[eye].messages.size()
          << " recorded camera pairs\n";
    } else if (!pairs[eye].why_not.empty()) {
      static_assert(boards::kEyes == 2);
      const bool both = eye == 0 && pairs[1].why_not == pairs[0].why_not;
      out << kSp1Names[eye] << (both ? std::string(", ") + kSp1Names[1] : std::string())
          << " stood in for: " << pairs[eye].why_not << "\n";
      if (both)
        break;
    }
  }
  StatePublisher state_channel;
  if (!share.empty()) {
    out << "shared memory: " << store.channel_count() << " channels under instance " << share
        << " (" << store.shm_bytes() << " bytes)\n";
    std::string why;
    if (!state_channel.open(share, why)) {
      err << "error: " << record::kReplayStateChannel << ": " << why << "\n";
      return 1;
    }
  }
  if (link.is_open())
    out << "operator station: steps by write_buffer to " << record::kReplayControlChannel << " at "
        << link.listen() << "\n";
  const std::string* step_text = run->find("physics_step_ns");
  const rcs::Nanos window = step_text != nullptr && std::atoll(step_text->c_str()) > 0
                                ? std::atoll(step_text->c_str())
                                : 10 * rcs::kNanosPerMilli;
  if (real_time)
    out << "approximate: a recording of " << *recorder
        << " (its inputs fed at the recorder's cycles, not when they were written; no --check)\n";
  board->start_lockstep(origin, /*send_start=*/false);
  if (options.step) {
    std::vector<std::uint64_t> generations(store.channel_count());
    LineInput input(in);
    record::ReplayState state;
    state.end_ns = end - origin;
    // What is under way (kNone: wait for the next); the first release shown runs unasked.
    Pace pace{Pace::Kind::kStep, 1, 0};
    const auto publish = [&](record::ReplayMode mode) {
      const rcs::Nanos next = board->executive().next_release_time();
      state.next_release_ns = next == rcs::Executive::kNoCycle || next >= end ? -1 : next - origin;
      state.mode = mode;
      state.run_to_s =
          pace.kind == Pace::Kind::kRunTo ? static_cast<double>(pace.run_to) * 1e-9 : -1.0;
      link.fill(state);
      state_channel.write(state);
    };
    for (;;) {
      const rcs::Nanos t = board->executive().next_release_time();
      if (t == rcs::Executive::kNoCycle || t >= end)
        break;
      // Before --from the releases run unasked; then each waits for its step, unless a run to
      // a time or on to the end is under way (a new station command replaces it).
      if (t >= from) {
        if (pace.kind == Pace::Kind::kRunTo && t - origin > pace.run_to)
          pace = Pace{};
        if (pace.kind == Pace::Kind::kNone) {
          publish(record::ReplayMode::kWaiting);
          out << "[Enter: next release, t T: run to T s, c: continue, q: quit] " << std::flush;
          pace = wait_for_pace(input, link, out);
          if (pace.kind == Pace::Kind::kQuit)
            break;
          if (pace.kind == Pace::Kind::kRunTo && t - origin > pace.run_to)
            pace = Pace{Pace::Kind::kStep, 1, 0};  // a time already passed: one release
          publish(record::ReplayMode::kRunning);
        } else if (link.is_open()) {
          if (Pace p = link.receive(out); p.kind != Pace::Kind::kNone)
            pace = p;
        }
      }
      for (std::size_t i = 0; i < store.channel_count(); ++i)
        generations[i] = store.core_at(i).generation();
      board->run_until(t + 1);
      board->flush_saves(30 * rcs::kNanosPerSecond);
      state.stamp_ns = t - origin;
      ++state.releases;
      if (t < from)
        continue;
      char when[32];
      std::snprintf(when, sizeof(when), "t %.3f s:", static_cast<double>(t - origin) * 1e-9);
      out << when;
      for (std::size_t i = 0; i < store.channel_count(); ++i)
        if (store.core_at(i).generation() != generations[i])
          out << " " << store.spec_at(i).name;
      out << "\n";
      if (pace.kind == Pace::Kind::kStep && --pace.steps == 0)
        pace = Pace{};
      publish(pace.kind == Pace::Kind::kNone ? record::ReplayMode::kWaiting
                                             : record::ReplayMode::kRunning);
    }
    pace = Pace{};
    publish(record::ReplayMode::kFinished);
  } else {
    // In the recorded run's windows (its physics steps), with its pending saves finished after
    // each, as the lockstep runner does: the nodes see their saves done in the same cycles.
    for (rcs::Nanos t = origin; t < end; t += window) {
      board->run_until(std::min(t + window, end));
      board->flush_saves(30 * rcs::kNanosPerSecond);
    }
  }
  checker.finish(end);
  if (!options.check)
    return 0;
  if (checker.first().found) {
    out << "first difference: " << checker.first().text << "\n";
    return 4;
  }
  out << "every output identical: " << checker.compared() << " messages compared (";
  const char* separator = "";
  for (const auto& [writer, count] : checker.compared_by_writer()) {
    out << separator << writer << " " << count;
    separator = ", ";
  }
  out << ")";
  for (std::size_t eye = 0; eye < boards::kEyes; ++eye)
    if (recorded_cameras[eye] != nullptr)
      out << "; " << kSp1Names[eye] << " read " << recorded_cameras[eye]->fed() << " pairs";
  out << "\n";
  return 0;
}

}  // namespace traverse::tools
