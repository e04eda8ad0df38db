// A POSIX shared-memory segment (shm_open + mmap) owned RAII-style, so a channel can live where
// another process (a second board process, the OCU bridge, a diagnostics tool) attaches to it by
// name (DESIGN.md section 4). Start-up only (errors are values carrying the errno text), except
// the attach() overload that formats into a caller's buffer, for reconnect paths (section 3).
//
// Ownership: the creating process keeps the segment's descriptor open and holds
// flock(LOCK_EX) on it for the segment's life. A lock nobody holds means the owner is gone (the
// kernel drops it when the process dies), so kReplaceStale may replace that segment but refuses
// one whose owner is alive. Only the holder of the lock on the file the name currently resolves
// to unlinks the name, so an old owner never removes a newer owner's segment. Attachers take no
// lock: a shared lock would conflict with the exclusive probe, and a tool still attached to a
// dead owner's segment would then block that owner's restart. See docs/channels.md.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace traverse::rcs {

enum class ShmError : std::uint8_t {
  kOk,
  kBadName,       // must be "/name": one leading slash, no other, at most 255 characters
  kBadSize,       // zero bytes requested
  kExists,        // create with kExclusive found one
  kInUse,         // create with kReplaceStale found one whose owner is alive (holds the lock)
  kNotFound,      // attach found none
  kOpenFailed,    // shm_open failed otherwise (see sys_errno)
  kResizeFailed,  // ftruncate
  kStatFailed,    // fstat
  kSizeMismatch,  // attach: the segment is not the size expected, or too big for size_t
  kMapFailed,     // mmap
  kLockFailed,    // flock failed other than "held by another owner"
};

struct ShmStatus {
  ShmError error = ShmError::kOk;
  int sys_errno = 0;
  std::string message;  // names the segment and says what failed, with strerror text
  bool ok() const { return error == ShmError::kOk; }
};

enum class ShmCreateMode : std::uint8_t {
  kExclusive,     // fail with kExists if the name is taken
  kReplaceStale,  // replace a segment whose owner is gone (kInUse if it is alive)
};

class ShmSegment {
 public:
  ShmSegment() = default;
  ~ShmSegment() { reset(); }
  ShmSegment(ShmSegment&& other) noexcept;
  ShmSegment& operator=(ShmSegment&& other) noexcept;
  ShmSegment(const ShmSegment&) = delete;
  ShmSegment& operator=(const ShmSegment&) = delete;

  // Creates `name` with `bytes` bytes (zero-filled) and maps it; `out` becomes its owner: it
  // holds the owner lock and unlinks the name when destroyed (if the name is still its segment).
  // On failure `out` is left empty.
  static ShmStatus create(std::string_view name, std::size_t bytes, ShmCreateMode mode,
                          ShmSegment& out);
  // Maps an existing segment; `expected_bytes` 0 accepts any size. Takes no lock, never unlinks.
  static ShmStatus attach(std::string_view name, std::size_t expected_bytes, ShmSegment& out);
  // The same for a reconnect path that must not allocate (a camera reader reattaching after its
  // writer restarted, docs/camera.md): the message attach() would give goes into `message`
  // (truncated to `message_bytes`, always terminated). Allocates nothing once `out` has held a
  // name at least as long (reset() keeps the name's storage), failures included.
  static ShmError attach(std::string_view name, std::size_t expected_bytes, ShmSegment& out,
                         char* message, std::size_t message_bytes);
  // shm_unlink; false if there was nothing to remove. For clean-up after crashed runs and tests:
  // it ignores the owner lock, so a live owner keeps a segment nobody new can attach to.
  static bool remove(std::string_view name);
  static bool valid_name(std::string_view name);

  // Unmaps; the owner also unlinks the name if it still resolves to this segment, then drops
  // the lock (processes still attached keep their mapping).
  void reset();
  // Gives up ownership and closes this process's descriptor: the name then outlives this object
  // (a forked child must not unlink). The lock goes only once no process holds the descriptor,
  // so a forked child releasing its copy leaves its parent the owner.
  void release_ownership();

  bool valid() const { return data_ != nullptr; }
  void* data() const { return data_; }
  std::size_t size() const { return size_; }
  const std::string& name() const { return name_; }
  bool owner() const { return owner_; }

 private:
  static ShmError attach_into(std::string_view name, std::size_t expected_bytes, ShmSegment& out,
                              char* message, std::size_t message_bytes, int* sys_errno);

  void* data_ = nullptr;
  std::size_t size_ = 0;
  std::string name_;
  int fd_ = -1;  // the owner's descriptor, holding the lock; -1 when not the owner
  bool owner_ = false;
};

}  // namespace traverse::rcs
