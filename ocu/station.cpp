#include "ocu/station.hpp"

#include <sys/stat.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "firmware_like/msg/catalog.hpp"
#include "firmware_like/msg/json_value.hpp"
#include "firmware_like/msg/schema_text.hpp"
#include "firmware_like/rcs/channel_store.hpp"
#include "firmware_like/rcs/kernel_messages.hpp"
#include "ocu/parameters.hpp"

namespace traverse::ocu {

namespace {

constexpr std::size_t kLogQueue = 256;
constexpr std::size_t kDrivenPathMax = 4000;  // 1 km at 0.25 m
constexpr double kDrivenStepM = 0.25;
constexpr std::int64_t kRestartCheckNs = 2'000'000'000;
constexpr std::int64_t kChannelTablePeriodNs = 1'000'000'000;

// MapLayers::cells, in CostSource order after the fused layer (msg/map_messages.hpp).
constexpr const char* kLayerNames[msg::kMapLayerCount] = {
    "fused", "stereo", "negative_obstacle", "colour", "terrain_learning", "contact"};

std::int64_t to_ns(double seconds) {
  return static_cast<std::int64_t>(seconds * 1e9);
}

const msg::FieldInfo* field_named(std::span<const msg::FieldInfo> rows, std::string_view name) {
  for (const msg::FieldInfo& f : rows) {
    if (name == f.name)
      return &f;
  }
  return nullptr;
}

// The integer value of a scalar integer field, or -1.
std::int64_t integer_field(std::span<const msg::FieldInfo> rows, std::string_view name,
                           const std::byte* bytes) {
  const msg::FieldInfo* f = field_named(rows, name);
  if (f == nullptr || f->count != 1)
    return -1;
  std::int64_t v = -1;
  switch (f->kind) {
    case msg::FieldKind::kU8:
      v = std::to_integer<std::uint8_t>(bytes[f->offset]);
      break;
    case msg::FieldKind::kU16: {
      std::uint16_t x;
      std::memcpy(&x, bytes + f->offset, 2);
      v = x;
      break;
    }
    case msg::FieldKind::kU32: {
      std::uint32_t x;
      std::memcpy(&x, bytes + f->offset, 4);
      v = x;
      break;
    }
    case msg::FieldKind::kI32: {
      std::int32_t x;
      std::memcpy(&x, bytes + f->offset, 4);
      v = x;
      break;
    }
    case msg::FieldKind::kI64:
    case msg::FieldKind::kU64:
      std::memcpy(&v, bytes + f->offset, 8);
      break;
    default:
      break;
  }
  return v;
}

// A camera frame's layout in its message: found by name, so any described image message with
// width, height and an RGB8 byte array (msg::CameraImage) is shown.
struct ImageFields {
  const msg::FieldInfo* pixels = nullptr;
};

ImageFields image_fields(const DescribedType& type) {
  ImageFields out;
  if (field_named(type.fields, "width") == nullptr || field_named(type.fields, "height") == nullptr)
    return out;
  for (const msg::FieldInfo& f : type.fields) {
    if (f.kind == msg::FieldKind::kU8 && f.count >= 3 * 64 * 48 &&
        (out.pixels == nullptr || f.count > out.pixels->count))
      out.pixels = &f;
  }
  return out;
}

template <class T>
bool as_message(const std::vector<std::byte>& bytes, T& out) {
  if (bytes.size() != sizeof(T))
    return false;
  std::memcpy(static_cast<void*>(&out), bytes.data(), sizeof(T));
  return true;
}

bool same_file(const struct stat& a, const struct stat& b) {
  return a.st_ino == b.st_ino && a.st_dev == b.st_dev;
}

const char* state_name(int state) {
  return rcs::to_string(static_cast<rcs::NodeState>(state));
}

std::string channel_table_schema() {
  return R"({"title":"traverse.OcuChannels","type":"object","properties":{"channels":{"type":"array","items":{"type":"object","properties":{"name":{"type":"string","description":"channel name"},"type":{"type":"string","description":"message type"},"attached":{"type":"boolean","description":"the station is attached to its segment"},"generation":{"type":"integer","description":"messages the vehicle has written to it"},"read":{"type":"integer","description":"messages the station has read"},"missed":{"type":"integer","description":"messages written that the station never read"},"error":{"type":"string","description":"why it is not attached"}}}}}})";
}

}  // namespace

struct Station::Tap {
  rcs::ChannelSpec spec;
  const DescribedType* type = nullptr;
  std::unique_ptr<rcs::ChannelStore> store;
  rcs::ChannelCore* core = nullptr;
  struct stat file_stat {};
  bool have_stat = false;
  std::int64_t next_attach_ns = 0;
  std::int64_t next_restart_check_ns = 0;
  std::string attach_error;
  std::uint64_t cursor = 0;
  std::vector<std::uintptr_t> scratch;
  std::vector<std::byte> latest;
  std::uint64_t latest_generation = 0;
  bool has_latest = false;
  std::vector<std::vector<std::byte>> fresh;  // read this round, oldest first
  std::size_t fresh_count = 0;
  std::uint64_t messages = 0;
  std::uint64_t missed = 0;
  bool needed = false;
  bool replay_only = false;  // replay_only_channel: listed only while attached
  // Events: the last state seen per node (NodeStatus) or per hierarchy entry.
  std::vector<std::pair<int, std::uint32_t>> seen;  // (state or health, deadline misses)
  std::vector<std::string> endpoints;  // where it may be: the whole vehicle's, the split's
};

Station::Station() = default;
Station::~Station() = default;

bool Station::init(const StationOptions& options, std::string& error) {
  options_ = options;
  if (!(options_.rate_hz >= 1.0 && options_.rate_hz <= 50.0)) {
    error = "the station's rate must be 1..50 Hz";
    return false;
  }
  if (!load_ocu_vehicle(options.vehicle_file, options.instance, options.board, vehicle_, error))
    return false;
  for (std::size_t i = 0; i < vehicle_.placement.channels.size(); ++i) {
    const rcs::ChannelSpec& spec = vehicle_.placement.channels[i];
    auto tap = std::make_unique<Tap>();
    tap->spec = spec;
    tap->endpoints = {spec.endpoint};
    if (i < vehicle_.split_endpoints.size() && !vehicle_.split_endpoints[i].empty())
      tap->endpoints.push_back(vehicle_.split_endpoints[i]);
    tap->replay_only = replay_only_channel(spec.name);
    tap->type = find_described_type(spec.type_id);
    if (tap->type == nullptr || tap->type->size != spec.message_size) {
      log(LogLevel::kWarning, "channel " + spec.name + ": type " + spec.type_name +
                                  " has no field table in this build; not shown");
      continue;
    }
    taps_.push_back(std::move(tap));
  }
  build_topics();
  std::vector<std::string> warnings;
  parameters_ = load_config_parameters(vehicle_.file.config_dir, warnings);
  for (std::string& w : warnings)
    log(LogLevel::kWarning, "parameters: " + w);
  next_due_ns_.assign(topics_.size(), 0);
  published_generation_.assign(topics_.size(), ~std::uint64_t{0});
  advertised_.clear();
  for (const Topic& t : topics_)
    advertised_.push_back(!t.replay_only);
  last_.assign(topics_.size(), nullptr);
  last_stamp_.assign(topics_.size(), 0);
  return true;
}

int Station::find_tap(const std::string& channel) const {
  for (std::size_t i = 0; i < taps_.size(); ++i) {
    if (taps_[i]->spec.name == channel)
      return static_cast<int>(i);
  }
  return -1;
}

void Station::build_topics() {
  const auto add = [this](std::string topic, std::string schema_name, std::string schema,
                          TopicKind kind, int tap, bool big) -> Topic& {
    Topic t;
    t.advert.id = static_cast<std::uint32_t>(topics_.size() + 1);
    t.advert.topic = std::move(topic);
    t.advert.encoding = "json";
    t.advert.schema_name = std::move(schema_name);
    t.advert.schema = std::move(schema);
    t.advert.schema_encoding = "jsonschema";
    t.kind = kind;
    t.tap = tap;
    t.big = big;
    topics_.push_back(std::move(t));
    return topics_.back();
  };
  for (std::size_t i = 0; i < taps_.size(); ++i) {
    const Tap& tap = *taps_[i];
    // Queued channels too keep their last message for a new subscriber: a command written once
    // at start-up is still the channel's latest value an operator wants to read.
    add("/traverse/" + tap.spec.name, tap.type->schema_name,
        msg::json_schema(tap.type->schema_name, tap.type->fields), TopicKind::kChannel,
        static_cast<int>(i), tap.spec.message_size > kBigMessageBytes)
        .replay_only = tap.replay_only;
  }
  // The well-known topics, each where its source channel is in the placement.
  for (const auto& [channel, topic] : {std::pair{"sp1_left.image", "/camera/left"},
                                       std::pair{"sp1_right.image", "/camera/right"}}) {
    const int tap = find_tap(channel);
    if (tap >= 0 && image_fields(*taps_[static_cast<std::size_t>(tap)]->type).pixels != nullptr)
      add(topic, kCompressedImageName, compressed_image_schema(), TopicKind::kCameraImage, tap,
          true);
  }
  for (const auto& [channel, prefix] :
       {std::pair{"wm1.layers", "/wm1/"}, std::pair{"wm2.layers", "/wm2/"}}) {
    const int tap = find_tap(channel);
    if (tap < 0 || taps_[static_cast<std::size_t>(tap)]->spec.type_id != msg::MapLayers::kTypeId)
      continue;
    for (int layer = 0; layer < msg::kMapLayerCount; ++layer) {
      add(std::string(prefix) + kLayerNames[layer], kGridName, grid_schema(), TopicKind::kGridLayer,
          tap, true)
          .layer = layer;
    }
  }
  for (const auto& [channel, prefix] :
       {std::pair{"wm1.surface", "/wm1/"}, std::pair{"wm2.surface", "/wm2/"}}) {
    const int tap = find_tap(channel);
    if (tap < 0 || taps_[static_cast<std::size_t>(tap)]->spec.type_id != msg::MapSurface::kTypeId)
      continue;
    add(std::string(prefix) + "confidence", kGridName, grid_schema(), TopicKind::kGridSurface, tap,
        true)
        .layer = 0;
    add(std::string(prefix) + "elevation", kGridName, grid_schema(), TopicKind::kGridSurface, tap,
        true)
        .layer = 1;
  }
  if (const int tap = find_tap("waypoints");
      tap >= 0 && taps_[static_cast<std::size_t>(tap)]->spec.type_id == msg::WaypointList::kTypeId)
    add("/plan", kPosesInFrameName, poses_in_frame_schema(), TopicKind::kPlan, tap, false);
  if (const int tap = find_tap("pose.local");
      tap >= 0 && taps_[static_cast<std::size_t>(tap)]->spec.type_id == msg::LocalPose::kTypeId) {
    add("/pose", kPoseInFrameName, pose_in_frame_schema(), TopicKind::kPose, tap, false);
    add("/driven_path", kPosesInFrameName, poses_in_frame_schema(), TopicKind::kDrivenPath, tap,
        false);
    add("/tf", kFrameTransformsName, frame_transforms_schema(), TopicKind::kTransforms, tap, false);
  }
  add("/log", kLogName, log_schema(), TopicKind::kLog, -1, false).keep_last = false;
  add("/ocu/channels", "traverse.OcuChannels", channel_table_schema(), TopicKind::kChannelTable, -1,
      false);
}

const Topic* Station::find_topic(std::uint32_t id) const {
  return id >= 1 && id <= topics_.size() ? &topics_[id - 1] : nullptr;
}

std::size_t Station::attached_count() const {
  std::size_t n = 0;
  for (const auto& tap : taps_)
    n += tap->core != nullptr ? 1 : 0;
  return n;
}

std::size_t Station::listed_count() const {
  std::size_t n = 0;
  for (const auto& tap : taps_)
    n += !tap->replay_only || tap->core != nullptr ? 1 : 0;
  return n;
}

void Station::log(LogLevel level, std::string message) {
  std::fprintf(stderr, "traverse-ocu: %s\n", message.c_str());
  const std::lock_guard lock(log_mutex_);
  if (log_queue_.size() >= kLogQueue)
    log_queue_.pop_front();
  log_queue_.emplace_back(level, std::move(message));
}

std::shared_ptr<const std::string> Station::last_message(std::uint32_t topic,
                                                         std::uint64_t& stamp_ns) const {
  const std::lock_guard lock(last_mutex_);
  if (topic < 1 || topic > last_.size())
    return nullptr;
  stamp_ns = last_stamp_[topic - 1];
  return last_[topic - 1];
}

bool Station::attach(Tap& tap, std::int64_t now_ns) {
  if (now_ns < tap.next_attach_ns)
    return false;
  tap.next_attach_ns = now_ns + to_ns(options_.attach_retry_s);
  rcs::ChannelPlacement one;
  one.source_file = vehicle_.placement.source_file;
  one.channels.push_back(tap.spec);
  std::unique_ptr<rcs::ChannelStore> store;
  std::string error;
  bool attached = false;
  for (const std::string& endpoint : tap.endpoints) {
    one.channels.front().endpoint = endpoint;
    store = std::make_unique<rcs::ChannelStore>();
    std::string why;
    if (store->init(one, rcs::ShmRole::kAttach, &why)) {
      tap.spec.endpoint = endpoint;
      attached = true;
      break;
    }
    error += (error.empty() ? "" : "; ") + why;
  }
  if (!attached) {
    if (error != tap.attach_error && !tap.attach_error.empty())
      log(LogLevel::kWarning, "channel " + tap.spec.name + ": " + error);
    tap.attach_error = error;
    return false;
  }
  tap.store = std::move(store);
  tap.core = tap.store->find(tap.spec.name);
  tap.have_stat = ::stat(("/dev/shm" + tap.spec.endpoint).c_str(), &tap.file_stat) == 0;
  tap.next_restart_check_ns = now_ns + kRestartCheckNs;
  tap.scratch.assign(tap.core->scratch_words(), 0);
  tap.latest.assign(tap.spec.message_size, std::byte{0});
  tap.has_latest = false;
  const std::uint64_t first = tap.core->first_generation();
  const std::uint64_t written = tap.core->generation() - first;
  // A queued channel's ring still holds its last slots: read those, then everything new.
  tap.cursor =
      tap.spec.mode == rcs::ChannelMode::kQueued
          ? tap.core->generation() - std::min<std::uint64_t>(written, tap.core->slot_count())
          : first;
  tap.fresh.assign(tap.spec.mode == rcs::ChannelMode::kQueued ? tap.core->slot_count() : 0,
                   std::vector<std::byte>(tap.spec.message_size));
  tap.attach_error.clear();
  tap.seen.clear();
  return true;
}

// A vehicle image that restarted made new segments under the same names; the old mapping would
// show its last messages for ever.
void Station::check_restart(Tap& tap) {
  struct stat now {};
  const bool present = ::stat(("/dev/shm" + tap.spec.endpoint).c_str(), &now) == 0;
  if (present && tap.have_stat && same_file(now, tap.file_stat))
    return;
  log(LogLevel::kWarning, "channel " + tap.spec.name + ": the vehicle's segment " +
                              (present ? "was replaced (vehicle restarted)" : "is gone") +
                              "; attaching again");
  tap.store.reset();
  tap.core = nullptr;
  tap.next_attach_ns = 0;
}

void Station::read(Tap& tap, std::int64_t now_ns, bool needed) {
  tap.fresh_count = 0;
  if (tap.core == nullptr)
    return;
  if (now_ns >= tap.next_restart_check_ns) {
    tap.next_restart_check_ns = now_ns + kRestartCheckNs;
    check_restart(tap);
    if (tap.core == nullptr)
      return;
  }
  if (!needed)
    return;
  if (tap.spec.mode == rcs::ChannelMode::kLatest) {
    const rcs::ReadResult r = tap.core->read(tap.cursor, tap.latest.data(), tap.scratch.data());
    if (r.is_new()) {
      tap.has_latest = true;
      tap.latest_generation = r.generation;
      ++tap.messages;
      tap.missed += r.missed;
    }
    return;
  }
  for (std::size_t i = 0; i < tap.fresh.size(); ++i) {
    const rcs::ReadResult r =
        tap.core->read(tap.cursor, tap.fresh[tap.fresh_count].data(), tap.scratch.data());
    if (!r.is_new())
      break;
    tap.missed += r.missed;
    ++tap.messages;
    tap.latest_generation = r.generation;
    ++tap.fresh_count;
    if (tap.fresh_count == tap.fresh.size())
      break;
  }
  if (tap.fresh_count > 0) {
    tap.latest = tap.fresh[tap.fresh_count - 1];
    tap.has_latest = true;
  }
}

void Station::publish(Sink& sink, std::uint32_t topic, std::uint64_t stamp_ns,
                      std::string payload) {
  auto shared = std::make_shared<const std::string>(std::move(payload));
  if (topics_[topic - 1].keep_last) {
    const std::lock_guard lock(last_mutex_);
    last_[topic - 1] = shared;
    last_stamp_[topic - 1] = stamp_ns;
  }
  sink.publish(Outgoing{topic, stamp_ns, std::move(shared)});
}

void Station::publish_channel(Sink& sink, const Topic& topic, Tap& tap) {
  const std::uint32_t id = topic.advert.id;
  const auto stamp = [&](const std::vector<std::byte>& bytes) {
    const std::int64_t s = integer_field(tap.type->fields, "stamp_ns", bytes.data());
    return static_cast<std::uint64_t>(s > 0 ? s : 0);
  };
  // Every message of a queued channel while someone watches; the newest one read while nobody
  // did (a command written once at start-up) when someone starts to, below.
  if (tap.spec.mode == rcs::ChannelMode::kQueued && !topic.big && tap.fresh_count > 0) {
    for (std::size_t i = 0; i < tap.fresh_count; ++i)
      publish(sink, id, stamp(tap.fresh[i]), msg::json_value(tap.type->fields, tap.fresh[i]));
    published_generation_[id - 1] = tap.latest_generation;
    return;
  }
  if (!tap.has_latest || published_generation_[id - 1] == tap.latest_generation)
    return;
  published_generation_[id - 1] = tap.latest_generation;
  publish(sink, id, stamp(tap.latest), msg::json_value(tap.type->fields, tap.latest));
}

void Station::publish_derived(Sink& sink, const Topic& topic, std::int64_t now_ns) {
  const std::uint32_t id = topic.advert.id;
  Tap* tap = topic.tap >= 0 ? taps_[static_cast<std::size_t>(topic.tap)].get() : nullptr;
  const bool fresh =
      tap != nullptr && tap->has_latest && published_generation_[id - 1] != tap->latest_generation;
  switch (topic.kind) {
    case TopicKind::kChannel:
      return;
    case TopicKind::kCameraImage: {
      if (!fresh)
        return;
      const ImageFields f = image_fields(*tap->type);
      const std::byte* bytes = tap->latest.data();
      const std::int64_t width = integer_field(tap->type->fields, "width", bytes);
      const std::int64_t height = integer_field(tap->type->fields, "height", bytes);
      if (width <= 0 || height <= 0 ||
          static_cast<std::uint64_t>(width * height * 3) > f.pixels->count)
        return;  // no frame yet (or a bad size): nothing to show
      published_generation_[id - 1] = tap->latest_generation;
      // The message's RGB8 bytes, wrapped without a copy; OpenCV encodes BGR.
      const cv::Mat rgb(static_cast<int>(height), static_cast<int>(width), CV_8UC3,
                        const_cast<std::byte*>(bytes + f.pixels->offset));
      cv::Mat bgr;
      cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
      std::vector<std::uint8_t> jpeg;
      if (!cv::imencode(".jpg", bgr, jpeg, {cv::IMWRITE_JPEG_QUALITY, options_.jpeg_quality}))
        return;
      const std::int64_t stamp = integer_field(tap->type->fields, "stamp_ns", bytes);
      const char* frame = topic.advert.topic == "/camera/left" ? "camera_left" : "camera_right";
      publish(sink, id, static_cast<std::uint64_t>(std::max<std::int64_t>(stamp, 0)),
              compressed_image_json(stamp, frame, "jpeg", jpeg));
      return;
    }
    case TopicKind::kGridLayer: {
      if (!fresh)
        return;
      static thread_local std::unique_ptr<msg::MapLayers> layers =
          std::make_unique<msg::MapLayers>();
      if (!as_message(tap->latest, *layers))
        return;
      published_generation_[id - 1] = tap->latest_generation;
      GridLayer g;
      g.stamp_ns = layers->stamp_ns;
      g.frame_id = layers->frame == msg::MapFrame::kGlobal ? kFrameUtm : kFrameLocal;
      g.origin_x_m = layers->origin_x_m;
      g.origin_y_m = layers->origin_y_m;
      g.cell_size_m = layers->cell_size_m;
      g.columns = msg::kLocalGridSize;
      g.rows = msg::kLocalGridSize;
      g.field_name = "cost";
      g.type = NumericType::kUint8;
      g.cells = std::as_bytes(std::span(layers->cells[topic.layer]));
      publish(sink, id, static_cast<std::uint64_t>(std::max<std::int64_t>(g.stamp_ns, 0)),
              grid_json(g));
      return;
    }
    case TopicKind::kGridSurface: {
      if (!fresh)
        return;
      static thread_local std::unique_ptr<msg::MapSurface> surface =
          std::make_unique<msg::MapSurface>();
      if (!as_message(tap->latest, *surface))
        return;
      published_generation_[id - 1] = tap->latest_generation;
      GridLayer g;
      g.stamp_ns = surface->stamp_ns;
      g.frame_id = surface->frame == msg::MapFrame::kGlobal ? kFrameUtm : kFrameLocal;
      g.origin_x_m = surface->origin_x_m;
      g.origin_y_m = surface->origin_y_m;
      g.cell_size_m = surface->cell_size_m;
      g.columns = msg::kLocalGridSize;
      g.rows = msg::kLocalGridSize;
      if (topic.layer == 0) {
        g.field_name = "confidence";
        g.type = NumericType::kUint8;
        g.cells = std::as_bytes(std::span(surface->confidence));
      } else {
        // -32768 (msg::kElevationUnknown) where no ground was seen.
        g.field_name = "elevation_cm";
        g.type = NumericType::kInt16;
        g.cells = std::as_bytes(std::span(surface->elevation_cm));
      }
      publish(sink, id, static_cast<std::uint64_t>(std::max<std::int64_t>(g.stamp_ns, 0)),
              grid_json(g));
      return;
    }
    case TopicKind::kPlan: {
      if (!fresh)
        return;
      static thread_local std::unique_ptr<msg::WaypointList> list =
          std::make_unique<msg::WaypointList>();
      if (!as_message(tap->latest, *list))
        return;
      published_generation_[id - 1] = tap->latest_generation;
      const std::size_t n = std::min<std::size_t>(list->count, msg::kWaypointCapacity);
      std::vector<Pose2d> poses(n);
      for (std::size_t i = 0; i < n; ++i) {
        const msg::Waypoint& w = list->points[i];
        // Each pose faces the next waypoint (the last keeps the previous heading).
        const msg::Waypoint& next = list->points[i + 1 < n ? i + 1 : i];
        const msg::Waypoint& from = i + 1 < n ? w : list->points[i > 0 ? i - 1 : i];
        poses[i] = Pose2d{w.x_m, w.y_m, std::atan2(next.y_m - from.y_m, next.x_m - from.x_m)};
      }
      publish(sink, id, static_cast<std::uint64_t>(std::max<std::int64_t>(list->stamp_ns, 0)),
              poses_in_frame_json(list->stamp_ns, kFrameLocal, poses));
      return;
    }
    case TopicKind::kPose:
    case TopicKind::kDrivenPath:
    case TopicKind::kTransforms: {
      if (!fresh)
        return;
      msg::LocalPose pose;
      if (!as_message(tap->latest, pose) || pose.valid == 0)
        return;
      published_generation_[id - 1] = tap->latest_generation;
      const Pose2d p{pose.x_m, pose.y_m, pose.yaw_rad};
      const auto stamp = static_cast<std::uint64_t>(std::max<std::int64_t>(pose.stamp_ns, 0));
      if (topic.kind == TopicKind::kPose) {
        publish(sink, id, stamp, pose_in_frame_json(pose.stamp_ns, kFrameLocal, p));
      } else if (topic.kind == TopicKind::kDrivenPath) {
        if (driven_generation_ == driven_.size() && !driven_.empty())
          return;  // nothing added since the last one sent
        driven_generation_ = driven_.size();
        publish(sink, id, stamp, poses_in_frame_json(driven_stamp_, kFrameLocal, driven_));
      } else {
        std::vector<Transform2d> transforms = {
            Transform2d{pose.stamp_ns, kFrameLocal, kFrameVehicle, p}};
        const int global_tap = find_tap("pose.global");
        if (global_tap >= 0) {
          msg::GlobalPose global;
          const Tap& g = *taps_[static_cast<std::size_t>(global_tap)];
          if (g.has_latest && as_message(g.latest, global) && global.valid != 0) {
            transforms.push_back(Transform2d{
                global.stamp_ns, kFrameUtm, kFrameLocal,
                Pose2d{global.transform_x_m, global.transform_y_m, global.transform_yaw_rad}});
          }
        }
        publish(sink, id, stamp, frame_transforms_json(transforms));
      }
      return;
    }
    case TopicKind::kLog: {
      std::deque<std::pair<LogLevel, std::string>> queue;
      {
        const std::lock_guard lock(log_mutex_);
        queue.swap(log_queue_);
      }
      for (auto& [level, message] : queue)
        publish(sink, id, static_cast<std::uint64_t>(now_ns),
                log_json(now_ns, level, message, "traverse-ocu"));
      return;
    }
    case TopicKind::kChannelTable: {
      if (now_ns - last_table_ns_ < kChannelTablePeriodNs)
        return;
      last_table_ns_ = now_ns;
      nlohmann::json list = nlohmann::json::array();
      for (const auto& t : taps_) {
        if (t->replay_only && t->core == nullptr)
          continue;
        list.push_back(
            {{"name", t->spec.name},
             {"type", t->spec.type_name},
             {"attached", t->core != nullptr},
             {"generation",
              t->core != nullptr ? t->core->generation() - t->core->first_generation() : 0},
             {"read", t->messages},
             {"missed", t->missed},
             {"error", t->attach_error}});
      }
      publish(sink, id, static_cast<std::uint64_t>(now_ns),
              nlohmann::json{{"channels", list}}.dump(-1, ' ', false,
                                                      nlohmann::json::error_handler_t::replace));
      return;
    }
  }
}

// Changes an operator wants told: a node going to error or back, a node's deadline misses, a
// hierarchy entry's health.
void Station::watch_events(Tap& tap) {
  if (!tap.has_latest)
    return;
  if (tap.spec.type_id == rcs::NodeStatus::kTypeId) {
    rcs::NodeStatus s;
    if (!as_message(tap.latest, s))
      return;
    const int state = static_cast<int>(s.state);
    if (tap.seen.empty()) {
      tap.seen.emplace_back(state, s.deadline_misses);
      return;
    }
    auto& [last_state, last_misses] = tap.seen.front();
    if (state != last_state) {
      log(s.state == rcs::NodeState::kError ? LogLevel::kError : LogLevel::kInfo,
          tap.spec.name + ": " + state_name(last_state) + " -> " + state_name(state) +
              (s.state == rcs::NodeState::kError ? " (error " + std::to_string(s.error_code) + ")"
                                                 : ""));
    }
    if (s.deadline_misses > last_misses) {
      log(LogLevel::kWarning,
          tap.spec.name + ": " + std::to_string(s.deadline_misses - last_misses) +
              " deadline miss(es), " + std::to_string(s.deadline_misses) + " in all");
    }
    tap.seen.front() = {state, s.deadline_misses};
    return;
  }
  if (tap.spec.type_id == rcs::HierarchyStatus::kTypeId) {
    static thread_local rcs::HierarchyStatus h;
    if (!as_message(tap.latest, h))
      return;
    const std::size_t n = std::min<std::size_t>(h.count, rcs::kMaxHierarchyNodes);
    if (tap.seen.size() != n) {
      tap.seen.assign(n, {-1, 0});
    }
    for (std::size_t i = 0; i < n; ++i) {
      const int health = static_cast<int>(h.entries[i].health);
      if (tap.seen[i].first >= 0 && tap.seen[i].first != health) {
        const bool bad = h.entries[i].health == rcs::NodeHealth::kDead ||
                         h.entries[i].health == rcs::NodeHealth::kError;
        log(bad ? LogLevel::kError : LogLevel::kInfo,
            std::string("hierarchy: ") + h.entries[i].name + " " +
                rcs::to_string(static_cast<rcs::NodeHealth>(tap.seen[i].first)) + " -> " +
                rcs::to_string(h.entries[i].health));
      }
      tap.seen[i].first = health;
    }
  }
}

void Station::step(std::int64_t now_ns, Sink& sink) {
  std::vector<std::string> attached;
  for (auto& tap : taps_) {
    if (tap->core == nullptr && attach(*tap, now_ns))
      attached.push_back(tap->spec.name);
  }
  if (!attached.empty()) {
    std::string names;
    for (std::size_t i = 0; i < attached.size() && i < 4; ++i)
      names += (i > 0 ? ", " : "") + attached[i];
    log(LogLevel::kInfo, "attached to " + std::to_string(attached.size()) +
                             " channel(s): " + names + (attached.size() > 4 ? ", ..." : "") + " (" +
                             std::to_string(attached_count()) + " of " +
                             std::to_string(listed_count()) + ")");
  }
  // Which big channels are wanted this round: those a subscribed topic needs and that are due.
  std::vector<bool> due(topics_.size(), false);
  for (auto& tap : taps_)
    tap->needed = tap->spec.message_size <= kBigMessageBytes;
  for (std::size_t i = 0; i < topics_.size(); ++i) {
    const Topic& t = topics_[i];
    if (!sink.wanted(t.advert.id) || now_ns < next_due_ns_[i])
      continue;
    due[i] = true;
    if (t.tap >= 0)
      taps_[static_cast<std::size_t>(t.tap)]->needed = true;
  }
  // Big channels are read only when a topic due this round needs them (each such topic waits
  // out its own period), so a map is copied about once a second, not ten times.
  for (auto& tap : taps_) {
    read(*tap, now_ns, tap->needed);
    if (tap->fresh_count > 0 || tap->spec.mode == rcs::ChannelMode::kLatest)
      watch_events(*tap);
  }
  // A replay's own channel is advertised while it is attached, and taken back when it goes.
  for (std::size_t i = 0; i < topics_.size(); ++i) {
    const Topic& t = topics_[i];
    if (!t.replay_only)
      continue;
    const bool attached_now = taps_[static_cast<std::size_t>(t.tap)]->core != nullptr;
    if (attached_now != advertised_[i]) {
      advertised_[i] = attached_now;
      if (!attached_now) {
        const std::lock_guard lock(last_mutex_);
        last_[i] = nullptr;  // a later replay's subscriber is not shown this one's end
      }
      sink.set_advertised(t.advert.id, attached_now);
    }
  }
  // The driven path grows whether or not anyone watches, so a late page sees the whole run.
  if (const int p = find_tap("pose.local"); p >= 0) {
    msg::LocalPose pose;
    const Tap& tap = *taps_[static_cast<std::size_t>(p)];
    if (tap.has_latest && as_message(tap.latest, pose) && pose.valid != 0) {
      const bool moved =
          driven_.empty() ||
          std::hypot(pose.x_m - driven_.back().x_m, pose.y_m - driven_.back().y_m) >= kDrivenStepM;
      if (moved) {
        if (driven_.size() >= kDrivenPathMax)
          driven_.erase(driven_.begin(), driven_.begin() + kDrivenPathMax / 2);
        driven_.push_back(Pose2d{pose.x_m, pose.y_m, pose.yaw_rad});
        driven_stamp_ = pose.stamp_ns;
        driven_generation_ = ~std::uint64_t{0};
      }
    }
  }
  for (std::size_t i = 0; i < topics_.size(); ++i) {
    if (!due[i])
      continue;
    const Topic& t = topics_[i];
    double period = 1.0 / options_.rate_hz;
    if (t.kind == TopicKind::kGridLayer || t.kind == TopicKind::kGridSurface)
      period = options_.grid_period_s;
    else if (t.kind == TopicKind::kCameraImage)
      period = options_.image_period_s;
    else if (t.big)
      period = options_.big_period_s;
    if (t.kind == TopicKind::kChannel) {
      publish_channel(sink, t, *taps_[static_cast<std::size_t>(t.tap)]);
    } else {
      publish_derived(sink, t, now_ns);
    }
    // Only a topic that had news waits out its period; one without stays due.
    next_due_ns_[i] = now_ns + to_ns(period) - to_ns(0.5 / options_.rate_hz);
  }
}

void Station::run(const std::atomic<bool>& stop, Sink& sink) {
  const std::int64_t period = to_ns(1.0 / options_.rate_hz);
  timespec now{};
  clock_gettime(CLOCK_MONOTONIC, &now);
  std::int64_t next = now.tv_sec * 1'000'000'000LL + now.tv_nsec;
  while (!stop.load()) {
    step(next, sink);
    next += period;
    clock_gettime(CLOCK_MONOTONIC, &now);
    const std::int64_t t = now.tv_sec * 1'000'000'000LL + now.tv_nsec;
    if (next < t)
      next = t;  // a slow round is not made up for with a burst
    const timespec wake{static_cast<time_t>(next / 1'000'000'000),
                        static_cast<long>(next % 1'000'000'000)};
    clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &wake, nullptr);
  }
}

}  // namespace traverse::ocu
