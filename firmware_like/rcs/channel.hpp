// Channels: one fixed-size message type per channel, latest-value or queued, over memory the
// caller provides (the store's arena or a POSIX shared-memory segment). DESIGN.md section 4, the
// NML role of paper section 2.1. How it works and why: docs/channels.md.
#pragma once

#include <atomic>
#include <cassert>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <memory>
#include <type_traits>

#include "firmware_like/rcs/channel_spec.hpp"
#include "firmware_like/rcs/message_type.hpp"

namespace traverse::rcs {

// kBusy: writer kept overwriting the slot during the read; nothing copied; try next cycle.
enum class ReadStatus : std::uint8_t { kNew, kNoNew, kBusy };

struct ReadResult {
  ReadStatus status;
  // Messages written since this reader's previous read that it will never see.
  std::uint64_t missed;
  // Generation of the message now in `out` (for kNoNew/kBusy: of the last one delivered).
  std::uint64_t generation;
  bool is_new() const { return status == ReadStatus::kNew; }
};

enum class ChannelError : std::uint8_t {
  kOk,
  kBadFormat,     // message size or slot count out of range
  kTooSmall,      // memory smaller than the layout needs
  kMisaligned,    // memory not aligned to kChannelAlignment
  kBadMagic,      // not a channel, or not yet formatted by its creator
  kBadVersion,    // formatted by a different layout version
  kTypeMismatch,  // carries another message type
  kSizeMismatch,  // same type id, other size: the two programs were built from different catalogs
  kModeMismatch,
  kSlotMismatch,
  kBadLayout,  // header fields inconsistent with each other
};
const char* to_string(ChannelError error);

constexpr std::uint32_t kChannelMagic = 0x43565254;  // "TRVC" in memory on little-endian
constexpr std::uint16_t kChannelLayoutVersion = 1;
constexpr std::size_t kChannelAlignment = 64;  // cache line: header counter and slots never share
// Both modes need two slots: the reader copies the newest slot while the writer fills the next.
constexpr std::uint32_t kChannelMinSlots = 2;
constexpr std::uint32_t kChannelMaxSlots = 1u << 16;
constexpr std::uint32_t kChannelMaxMessageSize = 64u << 20;
// A read retries this often when the writer laps it, then reports kBusy rather than spin.
constexpr int kChannelReadAttempts = 8;

// Untyped core: a header and a ring of slots over memory it does not own. Copyable handle; every
// copy refers to the same channel. One writer per channel (in any process), any number of readers.
class ChannelCore {
 public:
  // Slots actually used: at least kChannelMinSlots, rounded up to a power of two so that
  // `generation & (slots - 1)` stays continuous when the 64-bit generation wraps (2^64 is a
  // multiple of every power of two, and of nothing else). 0 when `requested` is out of range.
  static std::uint32_t slot_count_for(std::uint32_t requested);
  // Bytes a channel needs (the same for both modes); 0 when out of range.
  static std::size_t bytes_for(std::size_t message_size, std::uint32_t slots);

  // Lays out a new channel in `memory` (aligned to kChannelAlignment). The returned core is
  // invalid (see error()) on failure. `first_generation` is the generation of the first message;
  // tests start near UINT64_MAX to cross the wrap. Start-up only.
  static ChannelCore format(void* memory, std::size_t bytes, const MessageTypeInfo& type,
                            ChannelMode mode, std::uint32_t slots,
                            std::uint64_t first_generation = 0);
  // Binds to a channel another process (or an earlier format) laid out, checking magic, layout
  // version and that it carries `type` in `mode` with `slots` (as requested, rounded as above).
  static ChannelCore attach(void* memory, std::size_t bytes, const MessageTypeInfo& type,
                            ChannelMode mode, std::uint32_t slots);
  // Binds to whatever channel is there, checking only that its layout is sound (diagnostics).
  static ChannelCore attach_any(void* memory, std::size_t bytes);

  ChannelCore() = default;

  bool valid() const { return header_ != nullptr; }
  ChannelError error() const { return error_; }
  std::uint16_t type_id() const { return type_id_; }
  std::uint32_t message_size() const { return message_size_; }
  std::uint32_t slot_count() const { return mask_ + 1; }
  ChannelMode mode() const { return mode_; }
  std::size_t bytes() const { return bytes_; }
  const char* type_name() const;  // as the creator recorded it (truncated to 31 characters)
  std::uint64_t first_generation() const;
  // The generation counter: generation of the next message to be written.
  std::uint64_t generation() const;

  // Cycle path. `message` points at message_size() bytes. Never blocks or allocates.
  void write(const void* message);
  // Cycle path. `next` is the reader's cursor (generation it expects next; start it at
  // first_generation()). `scratch` holds scratch_words() words: a read lands there first and
  // reaches `out` only once verified untorn, so kBusy leaves `out` untouched.
  ReadResult read(std::uint64_t& next, void* out, std::uintptr_t* scratch) const;
  std::size_t scratch_words() const { return payload_words_; }

  // Per-slot sequence counter (odd while being written). For tests and diagnostics tools only.
  std::atomic<std::uint64_t>& slot_sequence(std::uint32_t slot) const;

  // The layout in memory; defined in channel.cpp (public only so its helpers can name them).
  struct Header;
  struct SlotHeader;

 private:
  static ChannelCore failed(ChannelError error);
  static ChannelCore bind(void* memory, std::size_t bytes);
  SlotHeader& slot(std::uint64_t generation) const;

  Header* header_ = nullptr;
  std::byte* slots_ = nullptr;
  std::size_t stride_ = 0;
  std::size_t payload_words_ = 0;
  std::size_t bytes_ = 0;
  std::uint32_t message_size_ = 0;
  std::uint32_t mask_ = 0;
  std::uint16_t type_id_ = 0;
  ChannelMode mode_ = ChannelMode::kLatest;
  ChannelError error_ = ChannelError::kOk;
};

template <Message T>
bool channel_carries(const ChannelCore& core) {
  return core.valid() && core.type_id() == T::kTypeId && core.message_size() == sizeof(T);
}

// Typed write end. Binding to a channel of another type leaves it invalid (and asserts in debug);
// the store refuses such a binding with a message first. write() on an invalid view does nothing.
template <Message T>
class ChannelWriter {
 public:
  ChannelWriter() = default;
  explicit ChannelWriter(ChannelCore& core) : core_(channel_carries<T>(core) ? &core : nullptr) {
    assert(core_ != nullptr && "ChannelWriter bound to a channel of another message type");
  }

  void write(const T& message) {
    if (core_ != nullptr)
      core_->write(&message);
  }
  bool valid() const { return core_ != nullptr; }
  // Generation the next write will carry (the channel's counter).
  std::uint64_t generation() const { return core_ != nullptr ? core_->generation() : 0; }
  ChannelCore* core() const { return core_; }

 private:
  ChannelCore* core_ = nullptr;
};

// Typed read end with its own cursor: several readers of one channel are independent. A new
// reader starts at the channel's first generation, so it sees (or counts as missed) everything.
// Messages up to kReaderStackScratchBytes are verified in a stack buffer; larger ones in a
// scratch buffer the reader allocates when bound (start-up), so copying a reader of a large type
// allocates; reading never does.
inline constexpr std::size_t kReaderStackScratchBytes = 1024;

template <Message T>
class ChannelReader {
 public:
  ChannelReader() = default;
  explicit ChannelReader(ChannelCore& core) : core_(channel_carries<T>(core) ? &core : nullptr) {
    assert(core_ != nullptr && "ChannelReader bound to a channel of another message type");
    if (core_ == nullptr)
      return;
    next_ = core_->first_generation();
    if constexpr (kHeapScratch)
      scratch_ = std::make_unique<std::uintptr_t[]>(kWords);
  }
  ChannelReader(const ChannelReader& other) : core_(other.core_), next_(other.next_) {
    if constexpr (kHeapScratch) {
      if (other.scratch_)
        scratch_ = std::make_unique<std::uintptr_t[]>(kWords);
    }
  }
  ChannelReader& operator=(const ChannelReader& other) {
    if (this != &other)
      *this = ChannelReader(other);
    return *this;
  }
  ChannelReader(ChannelReader&&) noexcept = default;
  ChannelReader& operator=(ChannelReader&&) noexcept = default;

  // Latest mode: the newest message if newer than the last read. Queued: the next unread one,
  // skipping ahead to the oldest still held when overrun (counted in `missed`).
  ReadResult read(T& out) {
    if (core_ == nullptr)
      return ReadResult{ReadStatus::kNoNew, 0, next_ - 1};
    if constexpr (kHeapScratch) {
      return core_->read(next_, &out, scratch_.get());
    } else {
      std::uintptr_t scratch[kWords];
      return core_->read(next_, &out, scratch);
    }
  }
  bool valid() const { return core_ != nullptr; }
  // Generation this reader expects next.
  std::uint64_t next_generation() const { return next_; }
  // Treats everything written so far as seen, not missed (a late attacher that wants only news).
  void skip_to_newest() {
    if (core_ != nullptr)
      next_ = core_->generation();
  }
  ChannelCore* core() const { return core_; }

 private:
  static constexpr std::size_t kWords =
      (sizeof(T) + sizeof(std::uintptr_t) - 1) / sizeof(std::uintptr_t);
  static constexpr bool kHeapScratch = sizeof(T) > kReaderStackScratchBytes;
  struct Empty {};
  using Scratch = std::conditional_t<kHeapScratch, std::unique_ptr<std::uintptr_t[]>, Empty>;

  ChannelCore* core_ = nullptr;
  [[no_unique_address]] Scratch scratch_{};
  std::uint64_t next_ = 0;
};

}  // namespace traverse::rcs
