// POSIX shared-memory segments for channels (DESIGN.md section 4).

// 64-bit off_t on 32-bit targets too, so a segment over 2 GiB gets a clear size error rather than
// EOVERFLOW from fstat. Nothing in the header depends on off_t.
#ifndef _FILE_OFFSET_BITS
#define _FILE_OFFSET_BITS 64
#endif

#include "firmware_like/rcs/shm_segment.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <utility>

namespace traverse::rcs {
namespace {

constexpr std::size_t kMaxNameLength = 255;  // NAME_MAX of the tmpfs behind /dev/shm
// Rounds of create-or-replace before giving up; each lost round means another process created
// or replaced the name between our steps.
constexpr int kCreateAttempts = 4;

ShmStatus failure(ShmError error, int sys_errno, std::string_view name, std::string_view what) {
  ShmStatus status;
  status.error = error;
  status.sys_errno = sys_errno;
  status.message = "shared memory '" + std::string(name) + "': " + std::string(what);
  if (sys_errno != 0)
    status.message += std::string(": ") + std::strerror(sys_errno);
  return status;
}

// failure()'s text, into a fixed buffer (truncated, always terminated) for the allocation-free
// attach.
void describe(char* message, std::size_t bytes, std::string_view name, const char* what,
              int sys_errno) {
  if (bytes == 0)
    return;
  const int length = static_cast<int>(name.size());
  if (sys_errno != 0)
    std::snprintf(message, bytes, "shared memory '%.*s': %s: %s", length, name.data(), what,
                  std::strerror(sys_errno));
  else
    std::snprintf(message, bytes, "shared memory '%.*s': %s", length, name.data(), what);
}

// True if `path` still resolves to the file open as `fd` (the name may have been unlinked and
// reused). `fd` keeps its inode alive, so the inode number cannot have been recycled.
bool name_resolves_to(const std::string& path, int fd) {
  struct stat mine {};
  if (fstat(fd, &mine) != 0)
    return false;
  const int now_fd = shm_open(path.c_str(), O_RDONLY, 0);
  if (now_fd < 0)
    return false;
  struct stat now {};
  const bool same =
      fstat(now_fd, &now) == 0 && now.st_dev == mine.st_dev && now.st_ino == mine.st_ino;
  close(now_fd);
  return same;
}

// kReplaceStale found `path` taken: unlinks it if its owner is gone. Ok means "try creating
// again" (replaced, or it vanished meanwhile).
ShmStatus unlink_if_stale(const std::string& path, std::string_view name) {
  const int fd = shm_open(path.c_str(), O_RDONLY, 0);
  if (fd < 0) {
    const int open_errno = errno;
    if (open_errno == ENOENT)
      return ShmStatus{};
    return failure(ShmError::kOpenFailed, open_errno, name, "cannot open it to check its owner");
  }
  if (flock(fd, LOCK_EX | LOCK_NB) != 0) {
    const int lock_errno = errno;
    close(fd);
    if (lock_errno == EWOULDBLOCK) {
      return failure(ShmError::kInUse, 0, name,
                     "in use by a running process (pid unknown; it holds the owner lock): "
                     "stop it or use another segment name");
    }
    return failure(ShmError::kLockFailed, lock_errno, name, "cannot check its owner lock");
  }
  // We hold the lock, so its owner is gone and no one else may unlink it now.
  if (name_resolves_to(path, fd))
    shm_unlink(path.c_str());
  close(fd);
  return ShmStatus{};
}

// Sizes, locks and maps a segment just created as `fd`. Ok: `*data` is mapped, `fd` stays open.
ShmStatus take_new(int fd, const std::string& path, std::string_view name, std::size_t bytes,
                   void** data, bool* lost_race) {
  *lost_race = false;
  if (flock(fd, LOCK_EX | LOCK_NB) != 0) {
    // A kReplaceStale creator elsewhere took it for stale in the instant before our lock.
    const int lock_errno = errno;
    if (lock_errno == EWOULDBLOCK) {
      return failure(ShmError::kInUse, 0, name,
                     "in use by a running process (pid unknown; another process is creating it)");
    }
    return failure(ShmError::kLockFailed, lock_errno, name, "cannot take the owner lock");
  }
  if (!name_resolves_to(path, fd)) {
    *lost_race = true;  // replaced between our create and our lock: not ours to size or unlink
    return ShmStatus{};
  }
  if (ftruncate(fd, static_cast<off_t>(bytes)) != 0) {
    const int truncate_errno = errno;
    shm_unlink(path.c_str());
    return failure(ShmError::kResizeFailed, truncate_errno, name,
                   "cannot size to " + std::to_string(bytes) + " bytes");
  }
  void* mapped = mmap(nullptr, bytes, PROT_READ | PROT_WRITE, MAP_SHARED, fd, 0);
  if (mapped == MAP_FAILED) {
    const int mmap_errno = errno;
    shm_unlink(path.c_str());
    return failure(ShmError::kMapFailed, mmap_errno, name, "mmap failed");
  }
  *data = mapped;
  return ShmStatus{};
}

}  // namespace

ShmSegment::ShmSegment(ShmSegment&& other) noexcept
    : data_(std::exchange(other.data_, nullptr)),
      size_(std::exchange(other.size_, 0)),
      name_(std::move(other.name_)),
      fd_(std::exchange(other.fd_, -1)),
      owner_(std::exchange(other.owner_, false)) {}

ShmSegment& ShmSegment::operator=(ShmSegment&& other) noexcept {
  if (this != &other) {
    reset();
    data_ = std::exchange(other.data_, nullptr);
    size_ = std::exchange(other.size_, 0);
    name_ = std::move(other.name_);
    fd_ = std::exchange(other.fd_, -1);
    owner_ = std::exchange(other.owner_, false);
  }
  return *this;
}

bool ShmSegment::valid_name(std::string_view name) {
  return name.size() >= 2 && name.size() <= kMaxNameLength && name.front() == '/' &&
         name.find('/', 1) == std::string_view::npos && name.find('\0') == std::string_view::npos;
}

ShmStatus ShmSegment::create(std::string_view name, std::size_t bytes, ShmCreateMode mode,
                             ShmSegment& out) {
  out.reset();
  if (!valid_name(name))
    return failure(ShmError::kBadName, 0, name, "invalid segment name");
  if (bytes == 0)
    return failure(ShmError::kBadSize, 0, name, "zero bytes requested");
  if (static_cast<std::uintmax_t>(bytes) >
      static_cast<std::uintmax_t>(std::numeric_limits<off_t>::max())) {
    return failure(ShmError::kBadSize, 0, name, "size does not fit off_t");
  }
  const std::string path(name);
  for (int attempt = 0; attempt < kCreateAttempts; ++attempt) {
    const int fd = shm_open(path.c_str(), O_RDWR | O_CREAT | O_EXCL, 0600);
    if (fd < 0) {
      const int open_errno = errno;
      if (open_errno != EEXIST || mode != ShmCreateMode::kReplaceStale) {
        return failure(open_errno == EEXIST ? ShmError::kExists : ShmError::kOpenFailed, open_errno,
                       name, "cannot create");
      }
      // Left by a run that died without unlinking, unless its owner still holds the lock.
      // Processes still attached to a replaced segment keep it, and talk to nobody.
      ShmStatus stale = unlink_if_stale(path, name);
      if (!stale.ok())
        return stale;
      continue;
    }
    void* data = nullptr;
    bool lost_race = false;
    ShmStatus status = take_new(fd, path, name, bytes, &data, &lost_race);
    if (!status.ok() || lost_race) {
      close(fd);
      if (!status.ok())
        return status;
      continue;
    }
    out.data_ = data;
    out.size_ = bytes;
    out.name_ = path;
    out.fd_ = fd;
    out.owner_ = true;
    return status;
  }
  return failure(ShmError::kOpenFailed, 0, name,
                 "cannot create: the name kept changing (other processes creating it too?)");
}

ShmStatus ShmSegment::attach(std::string_view name, std::size_t expected_bytes, ShmSegment& out) {
  char message[kMaxNameLength + 160];
  ShmStatus status;
  status.error = attach_into(name, expected_bytes, out, message, sizeof message, &status.sys_errno);
  if (!status.ok())
    status.message = message;
  return status;
}

ShmError ShmSegment::attach(std::string_view name, std::size_t expected_bytes, ShmSegment& out,
                            char* message, std::size_t message_bytes) {
  int sys_errno = 0;
  return attach_into(name, expected_bytes, out, message, message_bytes, &sys_errno);
}

// Both attach() overloads: formats into `message`, never into a std::string, and names the path
// in a stack buffer, so that a reconnect path allocates nothing.
ShmError ShmSegment::attach_into(std::string_view name, std::size_t expected_bytes, ShmSegment& out,
                                 char* message, std::size_t message_bytes, int* sys_errno) {
  out.reset();
  *sys_errno = 0;
  if (message_bytes > 0)
    message[0] = '\0';
  auto fail = [&](ShmError error, int error_number, const char* what) {
    *sys_errno = error_number;
    describe(message, message_bytes, name, what, error_number);
    return error;
  };
  if (!valid_name(name))
    return fail(ShmError::kBadName, 0, "invalid segment name");
  char path[kMaxNameLength + 1];
  std::memcpy(path, name.data(), name.size());  // valid_name: at most kMaxNameLength, no NUL
  path[name.size()] = '\0';
  const int fd = shm_open(path, O_RDWR, 0);
  if (fd < 0) {
    const int open_errno = errno;
    return fail(open_errno == ENOENT ? ShmError::kNotFound : ShmError::kOpenFailed, open_errno,
                "cannot attach");
  }
  struct stat info {};
  if (fstat(fd, &info) != 0) {
    const int stat_errno = errno;
    close(fd);
    return fail(ShmError::kStatFailed, stat_errno, "fstat failed");
  }
  char what[128];
  // off_t may be wider than size_t (32-bit targets): a bare cast would map a truncated size.
  if (info.st_size < 0 ||
      static_cast<std::uintmax_t>(info.st_size) >
          static_cast<std::uintmax_t>(std::numeric_limits<std::size_t>::max())) {
    close(fd);
    std::snprintf(what, sizeof what, "is %jd bytes, more than size_t holds (%ju)",
                  static_cast<std::intmax_t>(info.st_size),
                  static_cast<std::uintmax_t>(std::numeric_limits<std::size_t>::max()));
    return fail(ShmError::kSizeMismatch, 0, what);
  }
  const auto actual = static_cast<std::size_t>(info.st_size);
  if (actual == 0 || (expected_bytes != 0 && actual != expected_bytes)) {
    close(fd);
    if (expected_bytes != 0)
      std::snprintf(what, sizeof what, "is %zu bytes, expected %zu", actual, expected_bytes);
    else
      std::snprintf(what, sizeof what, "is %zu bytes, expected more than 0", actual);
    return fail(ShmError::kSizeMismatch, 0, what);
  }
  void* mapped = mmap(nullptr, actual, PROT_READ | PROT_WRITE, MAP_SHARED, fd, 0);
  const int mmap_errno = errno;
  close(fd);  // the mapping keeps the segment alive on its own; attachers hold no lock
  if (mapped == MAP_FAILED)
    return fail(ShmError::kMapFailed, mmap_errno, "mmap failed");
  out.data_ = mapped;
  out.size_ = actual;
  out.name_.assign(name);  // in the storage a previous name left, when it is long enough
  out.owner_ = false;
  return ShmError::kOk;
}

bool ShmSegment::remove(std::string_view name) {
  if (!valid_name(name))
    return false;
  return shm_unlink(std::string(name).c_str()) == 0;
}

void ShmSegment::release_ownership() {
  // close, never flock(LOCK_UN): the lock belongs to the open file description, which a forked
  // child shares with its parent, so LOCK_UN in the child would unlock the parent's segment.
  if (fd_ >= 0)
    close(fd_);
  fd_ = -1;
  owner_ = false;
}

void ShmSegment::reset() {
  if (data_ != nullptr)
    munmap(data_, size_);
  // Unlink while still holding the lock: no other process may unlink or replace it meanwhile.
  if (owner_ && fd_ >= 0 && !name_.empty() && name_resolves_to(name_, fd_))
    shm_unlink(name_.c_str());
  if (fd_ >= 0)
    close(fd_);  // drops the lock
  data_ = nullptr;
  size_ = 0;
  name_.clear();
  fd_ = -1;
  owner_ = false;
}

}  // namespace traverse::rcs
