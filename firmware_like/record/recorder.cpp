#include "firmware_like/record/recorder.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <utility>

#include "firmware_like/msg/json_value.hpp"
#include "firmware_like/msg/perception_messages.hpp"
#include "firmware_like/rcs/channel_store.hpp"
#include "firmware_like/rcs/thread_start.hpp"
#include "firmware_like/record/byte_ring.hpp"
#include "firmware_like/record/mcap_writer.hpp"
#include "firmware_like/record/message_schema.hpp"

namespace traverse::record {
namespace {

// What the cycle puts before each message's bytes in the ring.
struct EntryHeader {
  std::uint16_t channel;
  std::uint16_t reserved;
  std::uint32_t size;
  std::uint64_t generation;
  std::int64_t log_time;
};
static_assert(sizeof(EntryHeader) == 24);

constexpr std::size_t kMaxClosedFiles = 4096;  // sizes remembered for the disk budget (a ring)
constexpr std::size_t kMaxChunksPerFile = 4096;

bool ends_with(const std::string& s, const char* suffix) {
  const std::size_t n = std::strlen(suffix);
  return s.size() >= n && s.compare(s.size() - n, n, suffix) == 0;
}

}  // namespace

Recorder::Recorder() = default;

Recorder::~Recorder() {
  stop();
}

bool Recorder::init(rcs::ChannelStore& store, const RecorderOptions& options, std::string& error) {
  options_ = options;
  if (options.path.empty()) {
    error = "recorder: no file to record into";
    return false;
  }
  for (const std::string& name : options.channels) {
    if (store.find(name) == nullptr) {
      error = "recorder: no channel \"" + name + "\" to record";
      return false;
    }
  }
  writer_ = std::make_unique<McapWriter>();
  std::vector<std::pair<std::uint16_t, std::uint16_t>> schema_of_type;
  std::size_t largest = 0;
  for (std::size_t i = 0; i < store.channel_count(); ++i) {
    const rcs::ChannelSpec& spec = store.spec_at(i);
    if (!options.channels.empty() && std::find(options.channels.begin(), options.channels.end(),
                                               spec.name) == options.channels.end())
      continue;
    rcs::ChannelCore& core = store.core_at(i);
    const RecordedType* type = find_recorded_type(core.type_id());
    std::uint16_t schema = 0;
    if (type != nullptr) {
      const auto known = std::find_if(schema_of_type.begin(), schema_of_type.end(),
                                      [&](const auto& p) { return p.first == type->id; });
      if (known != schema_of_type.end()) {
        schema = known->second;
      } else {
        schema = writer_->add_schema(type->type_name, kSchemaEncoding, schema_text(*type));
        schema_of_type.emplace_back(type->id, schema);
      }
    }
    const std::pair<std::string, std::string> metadata[] = {
        {"type_name", spec.type_name},
        {"type_id", std::to_string(spec.type_id)},
        {"mode", rcs::to_string(spec.mode)},
        {"slots", std::to_string(core.slot_count())},
        {"storage", rcs::to_string(spec.storage)},
        // The node that writes it (replay stands in for it by this name), "" for none.
        {"writer", store.use(i).writer}};
    // A type outside the catalog (a board's own) is recorded as raw bytes without a schema.
    writer_->add_channel(schema, spec.name,
                         type != nullptr ? kMessageEncoding : "application/octet-stream", metadata);
    Source s;
    s.core = &core;
    s.next = core.first_generation();
    s.slots = core.slot_count();
    s.queued = core.mode() == rcs::ChannelMode::kQueued;
    if (core.type_id() == msg::CameraImage::kTypeId && options.image_period_s > 0.0)
      s.min_interval = static_cast<rcs::Nanos>(std::llround(options.image_period_s * 1e9));
    sources_.push_back(s);
    RecordedChannel c;
    c.topic = spec.name;
    c.type_name = spec.type_name;
    counts_.push_back(c);
    largest = std::max<std::size_t>(largest, core.message_size());
  }
  if (sources_.empty()) {
    error = "recorder: no channel to record";
    return false;
  }
  if (!options.metadata.empty())
    writer_->add_metadata("traverse.run", options.metadata);
  McapWriterOptions w;
  w.compression = options.compression;
  w.zstd_level = options.zstd_level;
  w.chunk_bytes = options.chunk_bytes;
  w.max_message_bytes = largest;
  w.max_chunks_per_file = kMaxChunksPerFile;
  if (!writer_->open(w, error))
    return false;
  const std::size_t entry = sizeof(EntryHeader) + largest;
  if (options.ring_bytes < 2 * entry + 64) {
    error = "recorder: ring_bytes " + std::to_string(options.ring_bytes) +
            " cannot hold two of the largest recorded message (" + std::to_string(largest) +
            " bytes)";
    return false;
  }
  ring_ = std::make_unique<ByteRing>(options.ring_bytes);
  scratch_ = std::make_unique<std::uintptr_t[]>(largest / sizeof(std::uintptr_t) + 1);
  const std::size_t n = sources_.size();
  dropped_ = std::make_unique<std::atomic<std::uint64_t>[]>(n);
  missed_ = std::make_unique<std::atomic<std::uint64_t>[]>(n);
  skipped_ = std::make_unique<std::atomic<std::uint64_t>[]>(n);
  recorded_ = std::make_unique<std::atomic<std::uint64_t>[]>(n);
  rotating_ = options.rotate_bytes > 0 || options.rotate_s > 0.0;
  stem_ = ends_with(options.path, ".mcap") ? options.path.substr(0, options.path.size() - 5)
                                           : options.path;
  closed_sizes_.assign(kMaxClosedFiles, 0);
  return true;
}

void Recorder::path_of(std::uint32_t index, char* out, std::size_t size) const {
  if (index == 0 && !rotating_)
    std::snprintf(out, size, "%s", options_.path.c_str());
  else
    std::snprintf(out, size, "%s_%04u.mcap", stem_.c_str(), static_cast<unsigned>(index));
}

std::vector<std::string> Recorder::files() const {
  std::vector<std::string> out;
  char path[4096];
  for (std::uint32_t i = oldest_index_; i <= file_index_ && started_; ++i) {
    path_of(i, path, sizeof(path));
    out.emplace_back(path);
  }
  return out;
}

bool Recorder::open_file(std::uint32_t index) {
  char path[4096];
  path_of(index, path, sizeof(path));
  file_first_time_ = -1;
  return writer_->begin_file(path) == WriteStatus::kOk;
}

bool Recorder::start(std::string& error, const rcs::Clock* clock) {
  clock_ = clock;
  if (!writer_ || started_) {
    error = "recorder: not initialised, or started twice";
    return false;
  }
  if (!open_file(0)) {
    char path[4096];
    path_of(0, path, sizeof(path));
    error = std::string("recorder: ") + path +
            ": cannot create: " + std::strerror(writer_->errno_value());
    return false;
  }
  started_ = true;
  thread_ = std::thread([this] {
    rcs::mark_helper_thread();  // outside every cycle: counted apart (allocation_counter.hpp)
    // What a new thread allocates on its first steps (its thread-local storage; under a
    // sanitizer, its runtime's) happens here, before start() returns: not after start-up.
    std::this_thread::sleep_for(std::chrono::microseconds(1));
    writer_ready_.store(true, std::memory_order_release);
    writer_loop();
  });
  while (!writer_ready_.load(std::memory_order_acquire))
    std::this_thread::yield();
  return true;
}

void Recorder::stop() {
  if (!started_ || stopped_)
    return;
  stop_.store(true, std::memory_order_release);
  if (thread_.joinable())
    thread_.join();
  stopped_ = true;
  for (std::size_t i = 0; i < counts_.size(); ++i) {
    counts_[i].recorded = recorded_[i].load(std::memory_order_relaxed);
    counts_[i].dropped = dropped_[i].load(std::memory_order_relaxed);
    counts_[i].missed = missed_[i].load(std::memory_order_relaxed);
    counts_[i].skipped = skipped_[i].load(std::memory_order_relaxed);
  }
}

void Recorder::run_cycle(const rcs::CycleContext& context) {
  if (!started_)
    return;
  for (std::size_t i = 0; i < sources_.size(); ++i) {
    Source& s = sources_[i];
    const std::size_t message_size = s.core->message_size();
    // A queued channel: every message since the last cycle (at most a ring's worth).
    const std::uint32_t reads = s.queued ? s.slots : 1;
    for (std::uint32_t k = 0; k < reads; ++k) {
      std::byte* room = ring_->reserve(sizeof(EntryHeader) + message_size);
      while (room == nullptr && options_.wait_for_room) {
        ::usleep(200);
        room = ring_->reserve(sizeof(EntryHeader) + message_size);
      }
      if (room == nullptr) {
        // No room: what is new is dropped, and the cursor moves past it.
        const std::uint64_t end = s.core->generation();
        const std::uint64_t unread = end - s.next;
        if (unread > 0 && unread < (std::uint64_t{1} << 62)) {
          const std::uint64_t held = s.queued ? std::min<std::uint64_t>(unread, s.slots) : 1;
          dropped_[i].fetch_add(held, std::memory_order_relaxed);
          missed_[i].fetch_add(unread - held, std::memory_order_relaxed);
          s.next = end;
        }
        break;
      }
      std::byte* message = room + sizeof(EntryHeader);
      const rcs::ReadResult r = s.core->read(s.next, message, scratch_.get());
      if (!r.is_new())
        break;
      if (r.missed > 0)
        missed_[i].fetch_add(r.missed, std::memory_order_relaxed);
      if (s.min_interval > 0 && s.kept_any && context.now - s.last_kept < s.min_interval) {
        skipped_[i].fetch_add(1, std::memory_order_relaxed);
        continue;
      }
      s.kept_any = true;
      s.last_kept = context.now;
      const std::size_t size = encoded_size(std::span<const std::byte>(message, message_size));
      const rcs::Nanos log_time =
          clock_ != nullptr ? std::max(context.now, clock_->now()) : context.now;
      const EntryHeader h{static_cast<std::uint16_t>(i), 0, static_cast<std::uint32_t>(size),
                          r.generation, log_time};
      std::memcpy(room, &h, sizeof(h));
      ring_->commit(sizeof(EntryHeader) + size);
    }
  }
}

void Recorder::writer_loop() {
  for (;;) {
    const std::span<const std::byte> record = ring_->peek();
    if (record.empty()) {
      if (stop_.load(std::memory_order_acquire)) {
        if (ring_->peek().empty())
          break;
        continue;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
      continue;
    }
    if (!write_one(record))
      write_errors_.fetch_add(1, std::memory_order_relaxed);
    ring_->pop();
  }
  if (writer_->file_open() && writer_->end_file() != WriteStatus::kOk)
    write_errors_.fetch_add(1, std::memory_order_relaxed);
}

bool Recorder::write_one(std::span<const std::byte> record) {
  EntryHeader h;
  std::memcpy(&h, record.data(), sizeof(h));
  const std::span<const std::byte> data = record.subspan(sizeof(h), h.size);
  if (writer_->file_open()) {
    const bool by_size =
        options_.rotate_bytes > 0 && writer_->file_bytes() >= options_.rotate_bytes;
    const bool by_time =
        options_.rotate_s > 0.0 && file_first_time_ >= 0 &&
        static_cast<double>(h.log_time - file_first_time_) >= options_.rotate_s * 1e9;
    if (by_size || by_time)
      rotate();
  }
  if (!writer_->file_open())
    return false;
  WriteStatus s = writer_->write_message(h.channel, static_cast<std::uint32_t>(h.generation),
                                         static_cast<std::uint64_t>(h.log_time),
                                         static_cast<std::uint64_t>(h.log_time), data);
  if (s == WriteStatus::kFileFull) {
    rotate();
    s = writer_->write_message(h.channel, static_cast<std::uint32_t>(h.generation),
                               static_cast<std::uint64_t>(h.log_time),
                               static_cast<std::uint64_t>(h.log_time), data);
  }
  if (s != WriteStatus::kOk)
    return false;
  if (file_first_time_ < 0)
    file_first_time_ = h.log_time;
  recorded_[h.channel].fetch_add(1, std::memory_order_relaxed);
  enforce_budget();
  return true;
}

void Recorder::rotate() {
  if (writer_->end_file() != WriteStatus::kOk)
    write_errors_.fetch_add(1, std::memory_order_relaxed);
  const std::uint64_t size = writer_->file_bytes();
  closed_sizes_[file_index_ % kMaxClosedFiles] = size;
  closed_total_ += size;
  ++file_index_;
  if (!open_file(file_index_))
    write_errors_.fetch_add(1, std::memory_order_relaxed);
  enforce_budget();
}

void Recorder::enforce_budget() {
  if (options_.disk_budget_bytes == 0)
    return;
  // The oldest closed files go first; the open one is never deleted.
  while (oldest_index_ < file_index_ &&
         closed_total_ + writer_->file_bytes() > options_.disk_budget_bytes) {
    char path[4096];
    path_of(oldest_index_, path, sizeof(path));
    ::unlink(path);
    closed_total_ -= closed_sizes_[oldest_index_ % kMaxClosedFiles];
    ++oldest_index_;
  }
}

std::string Recorder::counts_json() const {
  std::string out = "{\"channels\":[";
  for (std::size_t i = 0; i < counts_.size(); ++i) {
    const RecordedChannel& c = counts_[i];
    if (i > 0)
      out += ',';
    out += "{\"topic\":";
    msg::append_json_string(out, c.topic);
    out += ",\"type_name\":";
    msg::append_json_string(out, c.type_name);
    out += ",\"recorded\":" + std::to_string(c.recorded) +
           ",\"dropped\":" + std::to_string(c.dropped) + ",\"missed\":" + std::to_string(c.missed) +
           ",\"skipped\":" + std::to_string(c.skipped) + '}';
  }
  out += "],\"files\":[";
  const std::vector<std::string> paths = files();
  for (std::size_t i = 0; i < paths.size(); ++i) {
    if (i > 0)
      out += ',';
    msg::append_json_string(out, paths[i]);
  }
  out += "],\"write_errors\":" + std::to_string(write_errors()) + "}\n";
  return out;
}

std::string Recorder::write_counts_file() const {
  const std::string path = stem_ + ".counts.json";
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr)
    return "";
  const std::string json = counts_json();
  const bool ok = std::fwrite(json.data(), 1, json.size(), f) == json.size();
  return std::fclose(f) == 0 && ok ? path : "";
}

}  // namespace traverse::record
