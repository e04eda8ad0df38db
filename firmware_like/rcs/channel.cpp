// Channel core: layout, seqlocked slots, writer and reader (DESIGN.md section 4; docs/channels.md).
#include "firmware_like/rcs/channel.hpp"

#include <algorithm>
#include <bit>
#include <cstddef>
#include <cstring>
#include <limits>
#include <new>

#include "firmware_like/rcs/seqlock_words.hpp"

namespace traverse::rcs {

static_assert(std::atomic<std::uint64_t>::is_always_lock_free,
              "channels in shared memory need address-free 64-bit atomics");
static_assert(std::atomic<std::uint32_t>::is_always_lock_free);
static_assert(std::atomic_ref<std::uintptr_t>::is_always_lock_free);

struct ChannelCore::Header {
  std::atomic<std::uint32_t> magic;  // stored last by format(), so an attacher sees all or nothing
  std::uint16_t layout_version;
  std::uint16_t type_id;
  std::uint32_t message_size;
  std::uint32_t slot_count;
  std::uint32_t slot_stride;
  std::uint8_t mode;
  std::uint8_t reserved[3];
  std::uint64_t first_generation;
  std::uint64_t total_bytes;
  char type_name[32];
  // The only field written on the cycle path; its own cache line.
  alignas(kChannelAlignment) std::atomic<std::uint64_t> generation;
};

struct ChannelCore::SlotHeader {
  std::atomic<std::uint64_t> sequence;    // odd while the writer is inside the slot
  std::atomic<std::uint64_t> generation;  // of the message the slot holds
};

namespace {

constexpr std::size_t kWord = sizeof(std::uintptr_t);

// A cursor "ahead" of the writer by more than half the number space means the channel was
// recreated under the reader; it reads nothing rather than chase a bogus overrun.
constexpr std::uint64_t kReaderAheadLimit = std::uint64_t{1} << 63;

constexpr std::size_t round_up(std::size_t value, std::size_t to) {
  return (value + to - 1) / to * to;
}

constexpr std::size_t words_for(std::uint32_t message_size) {
  return (std::size_t{message_size} + kWord - 1) / kWord;
}

std::size_t stride_for(std::uint32_t message_size) {
  return round_up(sizeof(ChannelCore::SlotHeader) + words_for(message_size) * kWord,
                  kChannelAlignment);
}

std::uintptr_t* payload_of(ChannelCore::SlotHeader& slot) {
  return reinterpret_cast<std::uintptr_t*>(reinterpret_cast<std::byte*>(&slot) +
                                           sizeof(ChannelCore::SlotHeader));
}

bool valid_mode(std::uint8_t mode) {
  return mode == static_cast<std::uint8_t>(ChannelMode::kLatest) ||
         mode == static_cast<std::uint8_t>(ChannelMode::kQueued);
}

}  // namespace

static_assert(sizeof(ChannelCore::Header) == 192, "docs/channels.md documents this layout");
static_assert(offsetof(ChannelCore::Header, type_id) == 6);
static_assert(offsetof(ChannelCore::Header, first_generation) == 24);
static_assert(offsetof(ChannelCore::Header, type_name) == 40);
static_assert(offsetof(ChannelCore::Header, generation) == 128);
static_assert(sizeof(ChannelCore::SlotHeader) % kWord == 0);

const char* to_string(ChannelError error) {
  switch (error) {
    case ChannelError::kOk:
      return "ok";
    case ChannelError::kBadFormat:
      return "message size or slot count out of range";
    case ChannelError::kTooSmall:
      return "memory too small for the channel layout";
    case ChannelError::kMisaligned:
      return "memory not aligned to 64 bytes";
    case ChannelError::kBadMagic:
      return "no channel there (bad magic, or not formatted yet)";
    case ChannelError::kBadVersion:
      return "channel layout version differs";
    case ChannelError::kTypeMismatch:
      return "channel carries another message type";
    case ChannelError::kSizeMismatch:
      return "message size differs for the same type id";
    case ChannelError::kModeMismatch:
      return "channel mode differs";
    case ChannelError::kSlotMismatch:
      return "slot count differs";
    case ChannelError::kBadLayout:
      return "channel header is inconsistent";
  }
  return "unknown channel error";
}

std::uint32_t ChannelCore::slot_count_for(std::uint32_t requested) {
  if (requested > kChannelMaxSlots)
    return 0;
  return std::bit_ceil(std::max(requested, kChannelMinSlots));
}

std::size_t ChannelCore::bytes_for(std::size_t message_size, std::uint32_t slots) {
  const std::uint32_t count = slot_count_for(slots);
  if (count == 0 || message_size == 0 || message_size > kChannelMaxMessageSize)
    return 0;
  const auto size = static_cast<std::uint32_t>(message_size);
  const std::uint64_t total =
      std::uint64_t{sizeof(Header)} + std::uint64_t{count} * std::uint64_t{stride_for(size)};
  if (total > std::numeric_limits<std::size_t>::max())
    return 0;
  return static_cast<std::size_t>(total);
}

ChannelCore ChannelCore::failed(ChannelError error) {
  ChannelCore core;
  core.error_ = error;
  return core;
}

ChannelCore ChannelCore::format(void* memory, std::size_t bytes, const MessageTypeInfo& type,
                                ChannelMode mode, std::uint32_t slots,
                                std::uint64_t first_generation) {
  const std::size_t needed = bytes_for(type.size, slots);
  if (needed == 0 || !valid_mode(static_cast<std::uint8_t>(mode))) {
    return failed(ChannelError::kBadFormat);
  }
  if (memory == nullptr || reinterpret_cast<std::uintptr_t>(memory) % kChannelAlignment != 0) {
    return failed(ChannelError::kMisaligned);
  }
  if (bytes < needed)
    return failed(ChannelError::kTooSmall);

  auto* base = static_cast<std::byte*>(memory);
  auto* header = new (base) Header{};
  header->layout_version = kChannelLayoutVersion;
  header->type_id = type.id;
  header->message_size = type.size;
  header->slot_count = slot_count_for(slots);
  header->slot_stride = static_cast<std::uint32_t>(stride_for(type.size));
  header->mode = static_cast<std::uint8_t>(mode);
  header->first_generation = first_generation;
  header->total_bytes = needed;
  if (type.name != nullptr) {
    std::strncpy(header->type_name, type.name, sizeof(header->type_name) - 1);
  }
  for (std::uint32_t i = 0; i < header->slot_count; ++i) {
    std::byte* at = base + sizeof(Header) + std::size_t{i} * header->slot_stride;
    auto* slot_header = new (at) SlotHeader{};
    // Holds "the previous lap": no reader ever targets it, so an unwritten slot never matches.
    slot_header->generation.store(first_generation - header->slot_count + i,
                                  std::memory_order_relaxed);
    std::memset(at + sizeof(SlotHeader), 0, header->slot_stride - sizeof(SlotHeader));
  }
  header->generation.store(first_generation, std::memory_order_relaxed);
  header->magic.store(kChannelMagic, std::memory_order_release);
  return bind(memory, bytes);
}

ChannelCore ChannelCore::bind(void* memory, std::size_t bytes) {
  ChannelCore core;
  core.header_ = static_cast<Header*>(memory);
  core.slots_ = static_cast<std::byte*>(memory) + sizeof(Header);
  core.stride_ = core.header_->slot_stride;
  core.payload_words_ = words_for(core.header_->message_size);
  core.bytes_ = bytes;
  core.message_size_ = core.header_->message_size;
  core.mask_ = core.header_->slot_count - 1;
  core.type_id_ = core.header_->type_id;
  core.mode_ = static_cast<ChannelMode>(core.header_->mode);
  return core;
}

ChannelCore ChannelCore::attach_any(void* memory, std::size_t bytes) {
  if (memory == nullptr || reinterpret_cast<std::uintptr_t>(memory) % kChannelAlignment != 0) {
    return failed(ChannelError::kMisaligned);
  }
  if (bytes < sizeof(Header))
    return failed(ChannelError::kTooSmall);
  auto* header = static_cast<Header*>(memory);
  if (header->magic.load(std::memory_order_acquire) != kChannelMagic) {
    return failed(ChannelError::kBadMagic);
  }
  if (header->layout_version != kChannelLayoutVersion)
    return failed(ChannelError::kBadVersion);
  const std::uint32_t count = header->slot_count;
  if (!valid_mode(header->mode) || count < kChannelMinSlots || count > kChannelMaxSlots ||
      !std::has_single_bit(count) || header->message_size == 0 ||
      header->message_size > kChannelMaxMessageSize ||
      header->slot_stride != stride_for(header->message_size) ||
      header->total_bytes != bytes_for(header->message_size, count)) {
    return failed(ChannelError::kBadLayout);
  }
  if (header->total_bytes > bytes)
    return failed(ChannelError::kTooSmall);
  return bind(memory, bytes);
}

ChannelCore ChannelCore::attach(void* memory, std::size_t bytes, const MessageTypeInfo& type,
                                ChannelMode mode, std::uint32_t slots) {
  ChannelCore core = attach_any(memory, bytes);
  if (!core.valid())
    return core;
  if (core.type_id() != type.id)
    return failed(ChannelError::kTypeMismatch);
  if (core.message_size() != type.size)
    return failed(ChannelError::kSizeMismatch);
  if (core.mode() != mode)
    return failed(ChannelError::kModeMismatch);
  if (core.slot_count() != slot_count_for(slots))
    return failed(ChannelError::kSlotMismatch);
  return core;
}

const char* ChannelCore::type_name() const {
  return header_ != nullptr ? header_->type_name : "";
}

std::uint64_t ChannelCore::first_generation() const {
  return header_ != nullptr ? header_->first_generation : 0;
}

std::uint64_t ChannelCore::generation() const {
  return header_ != nullptr ? header_->generation.load(std::memory_order_acquire) : 0;
}

ChannelCore::SlotHeader& ChannelCore::slot(std::uint64_t generation) const {
  // Power-of-two ring: the low bits of the generation, continuous across the 2^64 wrap.
  const std::size_t index = static_cast<std::size_t>(generation & mask_);
  return *reinterpret_cast<SlotHeader*>(slots_ + index * stride_);
}

std::atomic<std::uint64_t>& ChannelCore::slot_sequence(std::uint32_t index) const {
  return slot(index).sequence;
}

void ChannelCore::write(const void* message) {
  // Single writer: nobody else stores the counter, so a relaxed load of our own value suffices.
  const std::uint64_t generation = header_->generation.load(std::memory_order_relaxed);
  SlotHeader& target = slot(generation);
  // `| 1` keeps the counter odd during the write even if a crashed writer left it odd.
  const std::uint64_t begin = (target.sequence.load(std::memory_order_relaxed) + 1) | 1;
  target.sequence.store(begin, std::memory_order_relaxed);
  fence_after_sequence_odd();
  target.generation.store(generation, std::memory_order_relaxed);
  store_words(payload_of(target), message, message_size_);
  target.sequence.store(begin + 1, std::memory_order_release);
  header_->generation.store(generation + 1, std::memory_order_release);
}

ReadResult ChannelCore::read(std::uint64_t& next, void* out, std::uintptr_t* scratch) const {
  const std::uint64_t first_unread = next;
  const std::uint64_t last_read = first_unread - 1;
  const std::uint64_t ring = std::uint64_t{mask_} + 1;
  // Extra distance from the writer after a collision: a queued reader at the tail of the ring
  // would otherwise lose every race against a writer that is refilling that very slot.
  std::uint64_t slack = 0;
  for (int attempt = 0; attempt < kChannelReadAttempts; ++attempt) {
    const std::uint64_t end = header_->generation.load(std::memory_order_acquire);
    const std::uint64_t unread = end - first_unread;  // modulo 2^64, so the wrap is harmless
    if (unread == 0 || unread >= kReaderAheadLimit) {
      return ReadResult{ReadStatus::kNoNew, 0, last_read};
    }
    std::uint64_t target = end - 1;
    if (mode_ == ChannelMode::kQueued) {
      const std::uint64_t keep = ring - slack;  // how far back we may still reach
      target = unread > keep ? end - keep : first_unread;
    }
    SlotHeader& source = slot(target);
    const std::uint64_t sequence = source.sequence.load(std::memory_order_acquire);
    if ((sequence & 1) == 0 && source.generation.load(std::memory_order_relaxed) == target) {
      load_words(scratch, payload_of(source), payload_words_);
      fence_before_sequence_check();
      if (source.sequence.load(std::memory_order_relaxed) == sequence) {
        std::memcpy(out, scratch, message_size_);
        next = target + 1;
        return ReadResult{ReadStatus::kNew, target - first_unread, target};
      }
    }
    slack = slack == 0 ? 1 : std::min(slack * 2, ring - 1);
  }
  return ReadResult{ReadStatus::kBusy, 0, last_read};
}

}  // namespace traverse::rcs
