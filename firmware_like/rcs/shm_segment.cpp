// POSIX shared-memory segments for channels (DESIGN.md section 4).
#include "firmware_like/rcs/shm_segment.hpp"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <limits>
#include <utility>

namespace traverse::rcs {
namespace {

constexpr std::size_t kMaxNameLength = 255;  // NAME_MAX of the tmpfs behind /dev/shm

ShmStatus failure(ShmError error, int sys_errno, std::string_view name, std::string_view what) {
  ShmStatus status;
  status.error = error;
  status.sys_errno = sys_errno;
  status.message = "shared memory '" + std::string(name) + "': " + std::string(what);
  if (sys_errno != 0)
    status.message += std::string(": ") + std::strerror(sys_errno);
  return status;
}

// Maps an open descriptor and closes it: the mapping keeps the segment alive on its own.
ShmStatus map_fd(int fd, std::string_view name, std::size_t bytes, void** data) {
  void* mapped = mmap(nullptr, bytes, PROT_READ | PROT_WRITE, MAP_SHARED, fd, 0);
  const int mmap_errno = errno;
  close(fd);
  if (mapped == MAP_FAILED)
    return failure(ShmError::kMapFailed, mmap_errno, name, "mmap failed");
  *data = mapped;
  return ShmStatus{};
}

}  // namespace

ShmSegment::ShmSegment(ShmSegment&& other) noexcept
    : data_(std::exchange(other.data_, nullptr)),
      size_(std::exchange(other.size_, 0)),
      name_(std::move(other.name_)),
      owner_(std::exchange(other.owner_, false)) {}

ShmSegment& ShmSegment::operator=(ShmSegment&& other) noexcept {
  if (this != &other) {
    reset();
    data_ = std::exchange(other.data_, nullptr);
    size_ = std::exchange(other.size_, 0);
    name_ = std::move(other.name_);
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
  if (bytes > static_cast<std::size_t>(std::numeric_limits<off_t>::max())) {
    return failure(ShmError::kBadSize, 0, name, "size does not fit off_t");
  }
  const std::string path(name);
  int fd = shm_open(path.c_str(), O_RDWR | O_CREAT | O_EXCL, 0600);
  if (fd < 0 && errno == EEXIST && mode == ShmCreateMode::kReplaceStale) {
    // Left by a run that crashed before unlinking; processes still attached keep the old one.
    shm_unlink(path.c_str());
    fd = shm_open(path.c_str(), O_RDWR | O_CREAT | O_EXCL, 0600);
  }
  if (fd < 0) {
    const int open_errno = errno;
    return failure(open_errno == EEXIST ? ShmError::kExists : ShmError::kOpenFailed, open_errno,
                   name, "cannot create");
  }
  if (ftruncate(fd, static_cast<off_t>(bytes)) != 0) {
    const int truncate_errno = errno;
    close(fd);
    shm_unlink(path.c_str());
    return failure(ShmError::kResizeFailed, truncate_errno, name,
                   "cannot size to " + std::to_string(bytes) + " bytes");
  }
  void* data = nullptr;
  ShmStatus status = map_fd(fd, name, bytes, &data);
  if (!status.ok()) {
    shm_unlink(path.c_str());
    return status;
  }
  out.data_ = data;
  out.size_ = bytes;
  out.name_ = path;
  out.owner_ = true;
  return status;
}

ShmStatus ShmSegment::attach(std::string_view name, std::size_t expected_bytes, ShmSegment& out) {
  out.reset();
  if (!valid_name(name))
    return failure(ShmError::kBadName, 0, name, "invalid segment name");
  const std::string path(name);
  const int fd = shm_open(path.c_str(), O_RDWR, 0);
  if (fd < 0) {
    const int open_errno = errno;
    return failure(open_errno == ENOENT ? ShmError::kNotFound : ShmError::kOpenFailed, open_errno,
                   name, "cannot attach");
  }
  struct stat info {};
  if (fstat(fd, &info) != 0) {
    const int stat_errno = errno;
    close(fd);
    return failure(ShmError::kStatFailed, stat_errno, name, "fstat failed");
  }
  const auto actual = static_cast<std::size_t>(info.st_size);
  if (actual == 0 || (expected_bytes != 0 && actual != expected_bytes)) {
    close(fd);
    return failure(ShmError::kSizeMismatch, 0, name,
                   "is " + std::to_string(actual) + " bytes, expected " +
                       (expected_bytes != 0 ? std::to_string(expected_bytes) : "more than 0"));
  }
  void* data = nullptr;
  ShmStatus status = map_fd(fd, name, actual, &data);
  if (!status.ok())
    return status;
  out.data_ = data;
  out.size_ = actual;
  out.name_ = path;
  out.owner_ = false;
  return status;
}

bool ShmSegment::remove(std::string_view name) {
  if (!valid_name(name))
    return false;
  return shm_unlink(std::string(name).c_str()) == 0;
}

void ShmSegment::reset() {
  if (data_ != nullptr)
    munmap(data_, size_);
  if (owner_ && !name_.empty())
    shm_unlink(name_.c_str());
  data_ = nullptr;
  size_ = 0;
  name_.clear();
  owner_ = false;
}

}  // namespace traverse::rcs
