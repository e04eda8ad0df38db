#include "firmware_like/rcs/saved_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdarg>
#include <cstdio>
#include <cstring>

#include "firmware_like/rcs/crc32c.hpp"
#include "firmware_like/rcs/wire.hpp"

namespace traverse::rcs {

namespace {

using PathBuffer = std::array<char, kSavedMaxPath + 8>;

// GNU strerror_r returns the text, XSI fills the buffer; accept either without allocating.
[[maybe_unused]] const char* pick_error_text(int /*xsi_result*/, const char* buffer) {
  return buffer;
}
[[maybe_unused]] const char* pick_error_text(const char* gnu_text, const char* /*buffer*/) {
  return gnu_text;
}

struct ErrorText {
  std::array<char, 96> buffer{};
  const char* text = nullptr;
  explicit ErrorText(int error) {
    text = pick_error_text(strerror_r(error, buffer.data(), buffer.size()), buffer.data());
  }
};

bool copy_path(std::string_view path, PathBuffer& out) {
  if (path.empty() || path.size() > kSavedMaxPath || path.find('\0') != std::string_view::npos)
    return false;
  std::memcpy(out.data(), path.data(), path.size());
  out[path.size()] = '\0';
  return true;
}

// The directory that holds `path`, for the fsync that makes the rename durable.
void directory_of(const PathBuffer& path, PathBuffer& out) {
  const char* slash = std::strrchr(path.data(), '/');
  if (slash == nullptr) {
    out[0] = '.';
    out[1] = '\0';
    return;
  }
  const std::size_t length =
      slash == path.data() ? 1 : static_cast<std::size_t>(slash - path.data());
  std::memcpy(out.data(), path.data(), length);
  out[length] = '\0';
}

class Fd {
 public:
  explicit Fd(int fd) : fd_(fd) {}
  ~Fd() {
    if (fd_ >= 0)
      ::close(fd_);
  }
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  int get() const { return fd_; }
  // Closes now and reports the result: for a written file, close can be the first to see an error.
  int close() {
    const int rc = ::close(fd_);
    fd_ = -1;
    return rc;
  }

 private:
  int fd_;
};

bool write_fully(int fd, const std::byte* data, std::size_t length) {
  while (length > 0) {
    const ssize_t n = ::write(fd, data, length);
    if (n < 0 && errno == EINTR)
      continue;
    if (n <= 0)
      return false;
    data += n;
    length -= static_cast<std::size_t>(n);
  }
  return true;
}

// Bytes read, or -1 on an I/O error; fewer than `length` means end of file.
long long read_fully(int fd, std::byte* data, std::size_t length) {
  std::size_t done = 0;
  while (done < length) {
    const ssize_t n = ::read(fd, data + done, length - done);
    if (n < 0 && errno == EINTR)
      continue;
    if (n < 0)
      return -1;
    if (n == 0)
      break;
    done += static_cast<std::size_t>(n);
  }
  return static_cast<long long>(done);
}

}  // namespace

SavedResult bad_payload(std::string_view path, const char* what) {
  SavedResult r;
  r.fail(SavedError::kBadPayload, "%.*s: bad payload (%s)", static_cast<int>(path.size()),
         path.data(), what);
  return r;
}

const char* to_string(SavedKind kind) {
  switch (kind) {
    case SavedKind::kMapMemory:
      return "map memory";
    case SavedKind::kRoute:
      return "route";
    case SavedKind::kColourModels:
      return "colour models";
    case SavedKind::kColourPrior:
      return "a priori colour model";
    case SavedKind::kTerrainModels:
      return "terrain models";
    case SavedKind::kOperatorCounter:
      return "operator counter";
    case SavedKind::kCounterEpoch:
      return "counter epoch";
    case SavedKind::kSavedSet:
      return "saved set";
  }
  return "unknown kind";
}

const char* to_string(SavedError error) {
  switch (error) {
    case SavedError::kNone:
      return "ok";
    case SavedError::kPathTooLong:
      return "path too long";
    case SavedError::kMissing:
      return "missing";
    case SavedError::kOpenFailed:
      return "cannot open";
    case SavedError::kReadFailed:
      return "read failed";
    case SavedError::kTruncated:
      return "truncated";
    case SavedError::kBadMagic:
      return "bad magic";
    case SavedError::kWrongFormatVersion:
      return "wrong format version";
    case SavedError::kHeaderChecksum:
      return "header checksum mismatch";
    case SavedError::kWrongKind:
      return "wrong kind";
    case SavedError::kWrongPayloadVersion:
      return "wrong payload version";
    case SavedError::kPayloadTooLarge:
      return "payload too large";
    case SavedError::kTrailingBytes:
      return "trailing bytes";
    case SavedError::kPayloadChecksum:
      return "payload checksum mismatch";
    case SavedError::kBadPayload:
      return "bad payload";
    case SavedError::kWriteFailed:
      return "save failed";
  }
  return "unknown error";
}

SavedResult& SavedResult::fail(SavedError e, const char* format, ...) {
  error = e;
  payload_length = 0;
  va_list args;
  va_start(args, format);
  std::vsnprintf(message.data(), message.size(), format, args);
  va_end(args);
  return *this;
}

std::array<std::byte, kSavedHeaderSize> make_header(SavedKind kind, std::uint16_t payload_version,
                                                    std::uint32_t payload_length,
                                                    std::uint32_t payload_crc) {
  std::array<std::byte, kSavedHeaderSize> h{};
  for (std::size_t i = 0; i < kSavedMagic.size(); ++i)
    h[kSavedOffsetMagic + i] = static_cast<std::byte>(kSavedMagic[i]);
  rcs::store_le16(&h[kSavedOffsetFormatVersion], kSavedFormatVersion);
  rcs::store_le16(&h[kSavedOffsetKind], static_cast<std::uint16_t>(kind));
  rcs::store_le16(&h[kSavedOffsetPayloadVersion], payload_version);
  rcs::store_le16(&h[kSavedOffsetReserved], 0);
  rcs::store_le32(&h[kSavedOffsetPayloadLength], payload_length);
  rcs::store_le32(&h[kSavedOffsetPayloadCrc], payload_crc);
  rcs::store_le32(&h[kSavedOffsetHeaderCrc],
                  rcs::crc32c_update(rcs::kCrc32cEmpty, h.data(), kSavedOffsetHeaderCrc));
  return h;
}

SavedResult save_file(std::string_view path, SavedKind kind, std::uint16_t payload_version,
                      std::span<const std::byte> payload) {
  const std::span<const std::byte> parts[1] = {payload};
  return save_file_parts(path, kind, payload_version, parts);
}

// Atomic replace: the new content goes to path.tmp and is fsynced before the rename, so the
// rename can only publish complete data; rename(2) swaps the directory entry in one step, so a
// reader (or a crash) sees the old file or the new one, never a mix; the directory fsync makes the
// new entry itself survive a power cut. A stale .tmp left by a crash is simply overwritten.
SavedResult save_file_parts(std::string_view path, SavedKind kind, std::uint16_t payload_version,
                            std::span<const std::span<const std::byte>> parts) {
  SavedResult r;
  PathBuffer target{}, temp{}, directory{};
  if (!copy_path(path, target)) {
    return r.fail(SavedError::kPathTooLong, "%.*s...: save failed: path too long (over %zu bytes)",
                  static_cast<int>(path.size() < 64 ? path.size() : 64), path.data(),
                  kSavedMaxPath);
  }
  const char* name = target.data();
  if (parts.size() > kSavedMaxParts)
    return r.fail(SavedError::kWriteFailed, "%s: save failed: too many payload parts", name);
  std::uint64_t length = 0;
  std::uint32_t crc = rcs::kCrc32cEmpty;
  for (const auto& part : parts) {
    length += part.size();
    crc = rcs::crc32c_update(crc, part);
  }
  if (length > 0xFFFFFFFFu)
    return r.fail(SavedError::kWriteFailed, "%s: save failed: payload over 4 GiB", name);
  std::memcpy(temp.data(), target.data(), path.size());
  std::memcpy(temp.data() + path.size(), ".tmp", 5);
  directory_of(target, directory);

  Fd fd(::open(temp.data(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644));
  if (fd.get() < 0) {
    const ErrorText why(errno);
    return r.fail(SavedError::kWriteFailed, "%s: save failed: cannot create %s (%s)", name,
                  temp.data(), why.text);
  }
  const auto header = make_header(kind, payload_version, static_cast<std::uint32_t>(length), crc);
  bool written = write_fully(fd.get(), header.data(), header.size());
  for (std::size_t i = 0; written && i < parts.size(); ++i)
    written = write_fully(fd.get(), parts[i].data(), parts[i].size());
  const char* step = !written ? "write" : ::fsync(fd.get()) != 0 ? "fsync" : nullptr;
  const int saved_errno = errno;
  if (fd.close() != 0 && step == nullptr)
    step = "close";
  if (step != nullptr) {
    const ErrorText why(step[0] == 'c' ? errno : saved_errno);
    ::unlink(temp.data());
    return r.fail(SavedError::kWriteFailed, "%s: save failed: %s of %s (%s)", name, step,
                  temp.data(), why.text);
  }
  if (::rename(temp.data(), target.data()) != 0) {
    const ErrorText why(errno);
    ::unlink(temp.data());
    return r.fail(SavedError::kWriteFailed, "%s: save failed: rename from %s (%s)", name,
                  temp.data(), why.text);
  }
  Fd dir(::open(directory.data(), O_RDONLY | O_DIRECTORY | O_CLOEXEC));
  if (dir.get() < 0 || ::fsync(dir.get()) != 0) {
    const ErrorText why(errno);
    return r.fail(
        SavedError::kWriteFailed,
        "%s: saved, but fsync of directory %s failed (%s); it may not survive a power cut", name,
        directory.data(), why.text);
  }
  return r;
}

SavedResult load_file(std::string_view path, SavedKind kind, std::uint16_t payload_version,
                      std::span<std::byte> buffer) {
  const std::span<std::byte> parts[1] = {buffer};
  return load_file_parts(path, kind, payload_version, parts);
}

SavedResult load_file_parts(std::string_view path, SavedKind kind, std::uint16_t payload_version,
                            std::span<const std::span<std::byte>> parts) {
  SavedResult r;
  PathBuffer target{};
  if (!copy_path(path, target)) {
    return r.fail(SavedError::kPathTooLong, "%.*s...: path too long (over %zu bytes)",
                  static_cast<int>(path.size() < 64 ? path.size() : 64), path.data(),
                  kSavedMaxPath);
  }
  const char* name = target.data();
  // O_NONBLOCK: a FIFO or device at the path must not hang start-up; it is refused below.
  Fd fd(::open(name, O_RDONLY | O_CLOEXEC | O_NONBLOCK));
  if (fd.get() < 0) {
    if (errno == ENOENT)
      return r.fail(SavedError::kMissing, "%s: missing (no such file)", name);
    const ErrorText why(errno);
    return r.fail(SavedError::kOpenFailed, "%s: cannot open (%s)", name, why.text);
  }
  struct stat st {};
  if (::fstat(fd.get(), &st) != 0) {
    const ErrorText why(errno);
    return r.fail(SavedError::kReadFailed, "%s: read failed (%s)", name, why.text);
  }
  if (!S_ISREG(st.st_mode))
    return r.fail(SavedError::kOpenFailed, "%s: cannot open (not a regular file)", name);
  const auto file_size = static_cast<unsigned long long>(st.st_size);

  std::array<std::byte, kSavedHeaderSize> h{};
  const long long got = read_fully(fd.get(), h.data(), h.size());
  if (got < 0) {
    const ErrorText why(errno);
    return r.fail(SavedError::kReadFailed, "%s: read failed (%s)", name, why.text);
  }
  if (static_cast<std::size_t>(got) < kSavedHeaderSize) {
    return r.fail(SavedError::kTruncated, "%s: truncated (expected at least %zu bytes, got %lld)",
                  name, kSavedHeaderSize, got);
  }
  for (std::size_t i = 0; i < kSavedMagic.size(); ++i) {
    if (h[kSavedOffsetMagic + i] != static_cast<std::byte>(kSavedMagic[i]))
      return r.fail(SavedError::kBadMagic, "%s: bad magic (not a Traverse saved file)", name);
  }
  // The version comes before the header CRC: a later format may lay its header out differently.
  const unsigned format = rcs::load_le16(&h[kSavedOffsetFormatVersion]);
  if (format != kSavedFormatVersion) {
    return r.fail(SavedError::kWrongFormatVersion,
                  "%s: wrong format version (file has %u, this build reads %u)", name, format,
                  static_cast<unsigned>(kSavedFormatVersion));
  }
  if (rcs::load_le32(&h[kSavedOffsetHeaderCrc]) !=
      rcs::crc32c_update(rcs::kCrc32cEmpty, h.data(), kSavedOffsetHeaderCrc)) {
    return r.fail(SavedError::kHeaderChecksum, "%s: header checksum mismatch", name);
  }
  if (rcs::load_le16(&h[kSavedOffsetReserved]) != 0) {
    return r.fail(SavedError::kWrongFormatVersion,
                  "%s: wrong format version (reserved header field set)", name);
  }
  const auto file_kind = static_cast<SavedKind>(rcs::load_le16(&h[kSavedOffsetKind]));
  if (file_kind != kind) {
    return r.fail(SavedError::kWrongKind, "%s: wrong kind (file holds %s (%u), expected %s)", name,
                  to_string(file_kind), static_cast<unsigned>(file_kind), to_string(kind));
  }
  const unsigned file_payload_version = rcs::load_le16(&h[kSavedOffsetPayloadVersion]);
  if (file_payload_version != payload_version) {
    return r.fail(SavedError::kWrongPayloadVersion,
                  "%s: wrong payload version (file has %u, expected %u)", name,
                  file_payload_version, static_cast<unsigned>(payload_version));
  }
  const std::uint32_t length = rcs::load_le32(&h[kSavedOffsetPayloadLength]);
  std::size_t capacity = 0;
  for (const auto& part : parts)
    capacity += part.size();
  if (length > capacity) {
    return r.fail(SavedError::kPayloadTooLarge,
                  "%s: payload too large (%u bytes, buffer holds %zu)", name,
                  static_cast<unsigned>(length), capacity);
  }
  const unsigned long long expected = kSavedHeaderSize + static_cast<unsigned long long>(length);
  if (file_size < expected) {
    return r.fail(SavedError::kTruncated, "%s: truncated (expected %llu bytes, got %llu)", name,
                  expected, file_size);
  }
  if (file_size > expected) {
    return r.fail(SavedError::kTrailingBytes, "%s: trailing bytes (expected %llu bytes, got %llu)",
                  name, expected, file_size);
  }
  std::uint32_t crc = rcs::kCrc32cEmpty;
  std::size_t remaining = length;
  for (std::size_t i = 0; i < parts.size() && remaining > 0; ++i) {
    const std::size_t want = parts[i].size() < remaining ? parts[i].size() : remaining;
    const long long n = read_fully(fd.get(), parts[i].data(), want);
    if (n < 0) {
      const ErrorText why(errno);
      return r.fail(SavedError::kReadFailed, "%s: read failed (%s)", name, why.text);
    }
    // The file shrank between fstat and read (another writer); report what was there.
    if (static_cast<std::size_t>(n) < want) {
      return r.fail(
          SavedError::kTruncated, "%s: truncated (expected %llu bytes, got %llu)", name, expected,
          static_cast<unsigned long long>(expected - remaining + static_cast<std::size_t>(n)));
    }
    crc = rcs::crc32c_update(crc, parts[i].data(), want);
    remaining -= want;
  }
  if (crc != rcs::load_le32(&h[kSavedOffsetPayloadCrc]))
    return r.fail(SavedError::kPayloadChecksum, "%s: payload checksum mismatch", name);
  r.payload_length = length;
  std::snprintf(r.message.data(), r.message.size(), "%s: ok", name);
  return r;
}

}  // namespace traverse::rcs
