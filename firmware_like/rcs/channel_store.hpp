// The channel store: builds every channel of a placement at start-up and hands out typed views
// (DESIGN.md section 4; the role of NML's buffer lines, paper section 2.1). Local and udp
// channels share one arena allocated in init(); shm channels get one segment each, created by
// the owning process (ShmRole::kCreate) and attached to by the others (ShmRole::kAttach).
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "firmware_like/rcs/channel.hpp"
#include "firmware_like/rcs/channel_spec.hpp"
#include "firmware_like/rcs/message_type.hpp"
#include "firmware_like/rcs/shm_segment.hpp"

namespace traverse::rcs {

enum class ShmRole : std::uint8_t {
  kCreate,  // owning process: creates each shm channel (replacing a stale segment, refusing one
            // whose owner is alive), unlinks at exit
  kAttach,  // any other process: each shm channel must exist and match the placement exactly
};

// Everything here is start-up code (std::string and friends allowed); the cores and views it
// hands out are the cycle path. The store must outlive every view, and does not move.
// Every `error` argument may be null; on failure it says which channel and why.
class ChannelStore {
 public:
  ChannelStore() = default;
  ~ChannelStore();
  ChannelStore(const ChannelStore&) = delete;
  ChannelStore& operator=(const ChannelStore&) = delete;

  // Test hook, before init(): the generation of every channel's first message (to cross the
  // 64-bit wrap). Attached shm channels keep their creator's.
  void set_first_generation(std::uint64_t generation) { first_generation_ = generation; }

  // Builds every channel once. On failure nothing is kept (no segment stays created).
  bool init(const ChannelPlacement& placement, ShmRole role, std::string* error);
  bool initialized() const { return initialized_; }

  ChannelCore* find(std::string_view name);
  const ChannelSpec* spec(std::string_view name) const;

  // Binds `out` if the channel carries T (same type id and size); else the error starts with
  // "FILE:LINE: " (the placement file and the channel's line; "FILE: " for a missing channel) and
  // names the channel and both types. One writer per channel per store.
  template <Message T>
  bool writer(std::string_view name, ChannelWriter<T>& out, std::string* error) {
    ChannelCore* core = bind(name, type_info_of<T>(), /*as_writer=*/true, error);
    if (core == nullptr)
      return false;
    out = ChannelWriter<T>(*core);
    return true;
  }
  template <Message T>
  bool reader(std::string_view name, ChannelReader<T>& out, std::string* error) {
    ChannelCore* core = bind(name, type_info_of<T>(), /*as_writer=*/false, error);
    if (core == nullptr)
      return false;
    out = ChannelReader<T>(*core);
    return true;
  }

  // Who uses which channel, for the board split (firmware_like/boards, docs/vehicle.md "The board
  // split"): while a binder is set, every writer()/reader() records it by that name against the
  // channel, so the board learns which node writes and which read each channel, and bridges the
  // ones whose ends run on different boards. "" stops recording.
  void set_binder(std::string_view node) { binder_ = std::string(node); }
  struct ChannelUse {
    std::string writer;                // "" when no recorded node writes it
    std::vector<std::string> readers;  // each recorded reader once
  };
  const ChannelUse& use(std::size_t index) const { return entries_[index].use; }
  const ChannelSpec& spec_at(std::size_t index) const { return entries_[index].spec; }
  ChannelCore& core_at(std::size_t index) { return entries_[index].core; }

  std::size_t channel_count() const { return entries_.size(); }
  std::size_t local_bytes() const { return arena_bytes_; }  // the arena (local and udp)
  std::size_t shm_bytes() const;                            // the segments this store maps
  std::size_t memory_bytes() const { return local_bytes() + shm_bytes(); }
  // One line per channel (name, type, mode, slots, storage, bytes) and the total, for programs.
  std::string summary() const;

 private:
  struct AlignedDelete {
    void operator()(std::byte* p) const;
  };
  struct Entry {
    ChannelSpec spec;
    ChannelCore core;
    int segment = -1;  // index in segments_, or -1 for the arena
    bool has_writer = false;
    ChannelUse use;
  };

  ChannelCore* bind(std::string_view name, const MessageTypeInfo& type, bool as_writer,
                    std::string* error);
  void clear();

  std::vector<Entry> entries_;
  std::string source_file_;  // the placement's, for bind errors
  std::vector<ShmSegment> segments_;
  std::unique_ptr<std::byte, AlignedDelete> arena_;
  std::size_t arena_bytes_ = 0;
  std::uint64_t first_generation_ = 0;
  std::string binder_;
  bool initialized_ = false;
};

const char* to_string(ChannelMode mode);
const char* to_string(ChannelStorage storage);

}  // namespace traverse::rcs
