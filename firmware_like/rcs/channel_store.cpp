// Channel store: start-up construction of every channel of a placement (DESIGN.md section 4).
#include "firmware_like/rcs/channel_store.hpp"

#include <algorithm>
#include <new>
#include <set>

namespace traverse::rcs {
namespace {

// "FILE:LINE" (or "FILE" for line 0), the start of every message about a channel.
std::string location(const std::string& source_file, int line) {
  // Appends only: GCC 12 at -O3 warns falsely (-Wrestrict) on "literal" + std::string.
  std::string at = source_file.empty() ? std::string("placement") : source_file;
  if (line > 0) {
    at += ':';
    at += std::to_string(line);
  }
  return at;
}

std::string where(const ChannelPlacement& placement, const ChannelSpec& spec) {
  std::string at = location(placement.source_file, spec.line);
  at += ": channel '";
  at += spec.name;
  at += "': ";
  return at;
}

void set_error(std::string* error, std::string text) {
  if (error != nullptr)
    *error = std::move(text);
}

std::string describe_type(std::string_view name, std::uint16_t id, std::uint32_t size) {
  return std::string(name.empty() ? "(unnamed)" : name) + " (type id " + std::to_string(id) + ", " +
         std::to_string(size) + " bytes)";
}

MessageTypeInfo type_of(const ChannelSpec& spec) {
  return MessageTypeInfo{spec.type_name.c_str(), spec.type_id, spec.message_size};
}

}  // namespace

const char* to_string(ChannelMode mode) {
  return mode == ChannelMode::kQueued ? "queued" : "latest";
}

const char* to_string(ChannelStorage storage) {
  switch (storage) {
    case ChannelStorage::kLocal:
      return "local";
    case ChannelStorage::kShm:
      return "shm";
    case ChannelStorage::kUdp:
      return "udp";
  }
  return "unknown";
}

void ChannelStore::AlignedDelete::operator()(std::byte* p) const {
  ::operator delete[](p, std::align_val_t{kChannelAlignment});
}

ChannelStore::~ChannelStore() {
  clear();
}

void ChannelStore::clear() {
  entries_.clear();   // source_file_ stays: a bind after a failed init still says which file
  segments_.clear();  // owners unlink here
  arena_.reset();
  arena_bytes_ = 0;
  initialized_ = false;
}

bool ChannelStore::init(const ChannelPlacement& placement, ShmRole role, std::string* error) {
  if (initialized_) {
    set_error(error, "channel store: init called twice");
    return false;
  }
  source_file_ = placement.source_file;
  // Check every spec before touching memory or the shm namespace.
  std::set<std::string, std::less<>> names;
  std::set<std::string, std::less<>> endpoints;
  std::size_t arena_bytes = 0;
  std::size_t shm_count = 0;
  for (const ChannelSpec& spec : placement.channels) {
    if (spec.name.empty()) {
      set_error(error, where(placement, spec) + "has no name");
      return false;
    }
    if (!names.insert(spec.name).second) {
      set_error(error, where(placement, spec) + "declared twice");
      return false;
    }
    if (spec.type_id == 0 || spec.message_size == 0) {
      set_error(error, where(placement, spec) + "message type '" + spec.type_name +
                           "' has no id or size (not in the catalog?)");
      return false;
    }
    const std::size_t bytes = ChannelCore::bytes_for(spec.message_size, spec.slots);
    if (bytes == 0) {
      set_error(error, where(placement, spec) + "message size " +
                           std::to_string(spec.message_size) + " or slot count " +
                           std::to_string(spec.slots) + " out of range");
      return false;
    }
    if (spec.storage == ChannelStorage::kShm) {
      if (!ShmSegment::valid_name(spec.endpoint)) {
        set_error(error, where(placement, spec) + "shm endpoint '" + spec.endpoint +
                             "' is not a segment name like /traverse.x");
        return false;
      }
      if (!endpoints.insert(spec.endpoint).second) {
        set_error(error, where(placement, spec) + "shm segment '" + spec.endpoint + "' used twice");
        return false;
      }
      ++shm_count;
    } else {
      arena_bytes += (bytes + kChannelAlignment - 1) / kChannelAlignment * kChannelAlignment;
    }
  }

  entries_.reserve(placement.channels.size());  // cores never move once handed out
  segments_.reserve(shm_count);
  if (arena_bytes > 0) {
    arena_.reset(static_cast<std::byte*>(
        ::operator new[](arena_bytes, std::align_val_t{kChannelAlignment})));
    arena_bytes_ = arena_bytes;
  }

  std::size_t arena_used = 0;
  for (const ChannelSpec& spec : placement.channels) {
    Entry entry;
    entry.spec = spec;
    const std::size_t bytes = ChannelCore::bytes_for(spec.message_size, spec.slots);
    if (spec.storage != ChannelStorage::kShm) {
      entry.core = ChannelCore::format(arena_.get() + arena_used, bytes, type_of(spec), spec.mode,
                                       spec.slots, first_generation_);
      arena_used += (bytes + kChannelAlignment - 1) / kChannelAlignment * kChannelAlignment;
    } else {
      ShmSegment segment;
      ShmStatus status =
          role == ShmRole::kCreate
              ? ShmSegment::create(spec.endpoint, bytes, ShmCreateMode::kReplaceStale, segment)
              : ShmSegment::attach(spec.endpoint, 0, segment);
      if (!status.ok()) {
        set_error(error, where(placement, spec) + status.message);
        clear();
        return false;
      }
      if (role == ShmRole::kCreate) {
        entry.core = ChannelCore::format(segment.data(), segment.size(), type_of(spec), spec.mode,
                                         spec.slots, first_generation_);
      } else {
        entry.core = ChannelCore::attach(segment.data(), segment.size(), type_of(spec), spec.mode,
                                         spec.slots);
        if (!entry.core.valid()) {
          const ChannelCore found = ChannelCore::attach_any(segment.data(), segment.size());
          std::string detail = to_string(entry.core.error());
          if (found.valid()) {
            detail += ": segment holds " +
                      describe_type(found.type_name(), found.type_id(), found.message_size()) +
                      ", " + to_string(found.mode()) + ", " + std::to_string(found.slot_count()) +
                      " slots; placement wants " +
                      describe_type(spec.type_name, spec.type_id, spec.message_size) + ", " +
                      to_string(spec.mode) + ", " +
                      std::to_string(ChannelCore::slot_count_for(spec.slots)) + " slots";
          }
          set_error(error,
                    where(placement, spec) + "shm segment '" + spec.endpoint + "': " + detail);
          clear();
          return false;
        }
      }
      entry.segment = static_cast<int>(segments_.size());
      segments_.push_back(std::move(segment));
    }
    if (!entry.core.valid()) {
      set_error(error, where(placement, spec) + to_string(entry.core.error()));
      clear();
      return false;
    }
    entries_.push_back(std::move(entry));
  }
  initialized_ = true;
  return true;
}

ChannelCore* ChannelStore::find(std::string_view name) {
  for (Entry& entry : entries_) {
    if (entry.spec.name == name)
      return &entry.core;
  }
  return nullptr;
}

const ChannelSpec* ChannelStore::spec(std::string_view name) const {
  for (const Entry& entry : entries_) {
    if (entry.spec.name == name)
      return &entry.spec;
  }
  return nullptr;
}

ChannelCore* ChannelStore::bind(std::string_view name, const MessageTypeInfo& type, bool as_writer,
                                std::string* error) {
  Entry* found = nullptr;
  for (Entry& entry : entries_) {
    if (entry.spec.name == name)
      found = &entry;
  }
  const char* role = as_writer ? "writer" : "reader";
  if (found == nullptr) {
    set_error(error, location(source_file_, 0) + ": no channel '" + std::string(name) +
                         "' in the placement (wanted a " + role + " for " +
                         describe_type(type.name, type.id, type.size) + ")");
    return nullptr;
  }
  const auto at = [&] { return location(source_file_, found->spec.line) + ": "; };
  const ChannelCore& core = found->core;
  if (core.type_id() != type.id || core.message_size() != type.size) {
    const std::string carried =
        found->spec.type_name.empty() ? std::string(core.type_name()) : found->spec.type_name;
    set_error(error, at() + "channel '" + found->spec.name + "' carries " +
                         describe_type(carried, core.type_id(), core.message_size()) + ", not " +
                         describe_type(type.name, type.id, type.size) + " (" + role + " refused)");
    return nullptr;
  }
  if (as_writer) {
    if (found->has_writer) {
      set_error(error,
                at() + "channel '" + found->spec.name + "' already has a writer in this process");
      return nullptr;
    }
    found->has_writer = true;
  }
  if (!binder_.empty()) {
    ChannelUse& use = found->use;
    if (as_writer)
      use.writer = binder_;
    else if (std::find(use.readers.begin(), use.readers.end(), binder_) == use.readers.end())
      use.readers.push_back(binder_);
  }
  return &found->core;
}

std::size_t ChannelStore::shm_bytes() const {
  std::size_t total = 0;
  for (const ShmSegment& segment : segments_)
    total += segment.size();
  return total;
}

std::string ChannelStore::summary() const {
  std::string text;
  for (const Entry& entry : entries_) {
    text +=
        entry.spec.name + "  " + entry.spec.type_name + "  " + to_string(entry.core.mode()) + "  " +
        std::to_string(entry.core.slot_count()) + " slots  " + to_string(entry.spec.storage) +
        (entry.spec.endpoint.empty() ? std::string() : " " + entry.spec.endpoint) + "  " +
        std::to_string(ChannelCore::bytes_for(entry.core.message_size(), entry.core.slot_count())) +
        " bytes\n";
  }
  text += "channels: " + std::to_string(entries_.size()) + ", memory " +
          std::to_string(memory_bytes()) + " bytes (local " + std::to_string(local_bytes()) +
          ", shm " + std::to_string(shm_bytes()) + ")\n";
  return text;
}

}  // namespace traverse::rcs
