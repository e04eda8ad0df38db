// A POSIX shared-memory segment (shm_open + mmap) owned RAII-style, so a channel can live where
// another process (a second board process, the OCU bridge, a diagnostics tool) attaches to it by
// name (DESIGN.md section 4). Start-up only: errors are values carrying the errno text.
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
  kNotFound,      // attach found none
  kOpenFailed,    // shm_open failed otherwise (see sys_errno)
  kResizeFailed,  // ftruncate
  kStatFailed,    // fstat
  kSizeMismatch,  // attach: the segment is not the size expected
  kMapFailed,     // mmap
};

struct ShmStatus {
  ShmError error = ShmError::kOk;
  int sys_errno = 0;
  std::string message;  // names the segment and says what failed, with strerror text
  bool ok() const { return error == ShmError::kOk; }
};

enum class ShmCreateMode : std::uint8_t {
  kExclusive,     // fail with kExists if the name is taken
  kReplaceStale,  // unlink a segment left by an earlier run, then create afresh
};

class ShmSegment {
 public:
  ShmSegment() = default;
  ~ShmSegment() { reset(); }
  ShmSegment(ShmSegment&& other) noexcept;
  ShmSegment& operator=(ShmSegment&& other) noexcept;
  ShmSegment(const ShmSegment&) = delete;
  ShmSegment& operator=(const ShmSegment&) = delete;

  // Creates `name` with `bytes` bytes (zero-filled) and maps it; `out` becomes its owner, which
  // unlinks the name when destroyed. On failure `out` is left empty.
  static ShmStatus create(std::string_view name, std::size_t bytes, ShmCreateMode mode,
                          ShmSegment& out);
  // Maps an existing segment; `expected_bytes` 0 accepts any size. Never unlinks.
  static ShmStatus attach(std::string_view name, std::size_t expected_bytes, ShmSegment& out);
  // shm_unlink; false if there was nothing to remove. For clean-up after crashed runs and tests.
  static bool remove(std::string_view name);
  static bool valid_name(std::string_view name);

  // Unmaps; the owner also unlinks the name (processes still attached keep their mapping).
  void reset();
  // Gives up ownership: the name then outlives this object (a forked child must not unlink).
  void release_ownership() { owner_ = false; }

  bool valid() const { return data_ != nullptr; }
  void* data() const { return data_; }
  std::size_t size() const { return size_; }
  const std::string& name() const { return name_; }
  bool owner() const { return owner_; }

 private:
  void* data_ = nullptr;
  std::size_t size_ = 0;
  std::string name_;
  bool owner_ = false;
};

}  // namespace traverse::rcs
