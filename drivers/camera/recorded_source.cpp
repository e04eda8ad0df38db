// Recorded stereo source (recorded_source.hpp). open() flattens the index into fixed arrays and
// takes one staging buffer for a pair. A grab builds each file name in a fixed char buffer, reads
// the PNM header with pread() and the pixel bytes with pread() straight into staging, and copies
// the pair into the caller's slot only when both files were complete and valid, so a bad file
// never shows half a frame and never disturbs the previous one. Nothing on that path allocates.
#include "drivers/camera/recorded_source.hpp"

#include <fcntl.h>
#include <limits.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <vector>

#include "drivers/camera/recorded_index.hpp"

namespace traverse::drivers::camera {

struct RecordedSource::Impl {
  std::size_t pairs = 0;
  std::unique_ptr<rcs::Nanos[]> timestamps;
  std::unique_ptr<std::size_t[]> name_offsets;  // two a pair (left, right) into `names`
  std::unique_ptr<char[]> names;                // NUL-terminated, as written in the index
  std::unique_ptr<std::uint8_t[]> staging;      // left then right, format.bytes() each
  rcs::Nanos lap_period = 0;
  // The index as parsed, so reopen() can tell that the recording is still the one in memory.
  off_t index_bytes = 0;
  timespec index_modified{};
  char index[PATH_MAX] = {};
  char directory[PATH_MAX] = {};
  char path[PATH_MAX] = {};  // the file being read
  std::uint8_t header[kPnmMaxHeaderBytes] = {};
};

namespace {

// Reads up to `size` bytes at `offset`; `got` is what arrived before end of file. False on error.
bool pread_all(int fd, std::uint8_t* data, std::size_t size, off_t offset, std::size_t& got) {
  got = 0;
  while (got < size) {
    const ssize_t n = ::pread(fd, data + got, size - got, offset + static_cast<off_t>(got));
    if (n < 0) {
      if (errno == EINTR)
        continue;
      return false;
    }
    if (n == 0)
      break;
    got += static_cast<std::size_t>(n);
  }
  return true;
}

// True when the file starts with the PNG signature (checked at open(), so a PNG recording is
// refused with a message instead of dropping every frame).
bool is_png(const std::string& path) {
  static constexpr std::uint8_t kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0)
    return false;  // unreadable now: grab() counts it if it stays so
  std::uint8_t head[8] = {};
  std::size_t got = 0;
  const bool ok = pread_all(fd, head, sizeof head, 0, got);
  ::close(fd);
  return ok && got == sizeof head && std::memcmp(head, kSignature, sizeof head) == 0;
}

GrabError grab_error_for(PnmError reason) {
  switch (reason) {
    case PnmError::kRead:
      return GrabError::kRead;
    case PnmError::kWrongFormat:
    case PnmError::kWrongSize:
      return GrabError::kSizeMismatch;
    default:
      return GrabError::kDecode;
  }
}

}  // namespace

RecordedSource::RecordedSource(RecordedSourceConfig config) : config_(std::move(config)) {}
RecordedSource::~RecordedSource() = default;

std::size_t RecordedSource::pair_count() const {
  return impl_ ? impl_->pairs : 0;
}

bool RecordedSource::open(OpenError& error) {
  close();
  impl_.reset();  // a failed open leaves nothing for reopen() to replay
  if (!config_.format.valid()) {
    error = OpenError{config_.directory, 0,
                      "invalid image size " + std::to_string(config_.format.width) + "x" +
                          std::to_string(config_.format.height)};
    return false;
  }
  std::vector<RecordedPair> pairs;
  std::size_t max_bytes = 0;
  if (!load_recorded_index(config_.directory, pairs, max_bytes, error))
    return false;
  namespace fs = std::filesystem;
  const std::string index = (fs::path(config_.directory) / kRecordedIndexName).string();
  auto impl = std::make_unique<Impl>();
  std::size_t name_bytes = 0;
  for (const RecordedPair& pair : pairs) {
    for (const std::string* name : {&pair.left, &pair.right}) {
      const std::string file = (fs::path(config_.directory) / *name).string();
      if (config_.directory.size() + 1 + name->size() >= sizeof impl->path) {
        error = OpenError{index, pair.line, "image path '" + file + "' is longer than PATH_MAX"};
        return false;
      }
      if (is_png(file)) {
        error = OpenError{index, pair.line,
                          "image '" + file +
                              "' is PNG; recorded frames must be binary PGM (P5, grey) or PPM "
                              "(P6, colour) with maxval 255. Record with the simulator or the "
                              "recorder (they write PNM) or convert it (see docs/camera.md)"};
        return false;
      }
      name_bytes += name->size() + 1;
    }
  }
  std::snprintf(impl->directory, sizeof impl->directory, "%s", config_.directory.c_str());
  std::snprintf(impl->index, sizeof impl->index, "%s", index.c_str());
  struct stat index_info {};
  if (::stat(impl->index, &index_info) == 0) {  // it was just read; a failure only disables the
    impl->index_bytes = index_info.st_size;     // change check (st_size stays 0)
    impl->index_modified = index_info.st_mtim;
  }
  impl->pairs = pairs.size();
  impl->timestamps = std::make_unique<rcs::Nanos[]>(pairs.size());
  impl->name_offsets = std::make_unique<std::size_t[]>(2 * pairs.size());
  impl->names = std::make_unique<char[]>(name_bytes);
  std::size_t used = 0;
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    impl->timestamps[i] = pairs[i].timestamp;
    const std::string* names[2] = {&pairs[i].left, &pairs[i].right};
    for (std::size_t side = 0; side < 2; ++side) {
      impl->name_offsets[2 * i + side] = used;
      std::memcpy(impl->names.get() + used, names[side]->c_str(), names[side]->size() + 1);
      used += names[side]->size() + 1;
    }
  }
  impl->staging = std::make_unique<std::uint8_t[]>(2 * config_.format.bytes());
  // A lap lasts the recording's span plus one mean frame gap, so looped time keeps increasing.
  const std::size_t n = pairs.size();
  const rcs::Nanos span = pairs.back().timestamp - pairs.front().timestamp;
  impl->lap_period =
      n > 1 ? span + span / static_cast<rcs::Nanos>(n - 1) : 100 * rcs::kNanosPerMilli;
  impl_ = std::move(impl);
  start_replay();
  return true;
}

void RecordedSource::start_replay() {
  counters_ = FrameCounters{};
  for (std::uint64_t& count : errors_)
    count = 0;
  last_error_ = PnmError::kNone;
  position_ = 0;
  lap_ = 0;
  sequence_ = 0;
  open_ = true;
}

bool RecordedSource::reopen(ReopenError& error) {
  if (!impl_) {  // never opened: the first open parses the index and takes the buffers
    OpenError open_error;
    if (open(open_error))
      return true;
    error.set(open_error);
    return false;
  }
  close();
  // The index in memory is replayed; the one on disk must still be there (a removable disk) and
  // unchanged, or the replay would not be the recording the operator sees there.
  struct stat info {};
  if (::stat(impl_->index, &info) != 0) {
    char reason[128];
    std::snprintf(reason, sizeof reason, "cannot read: %s", std::strerror(errno));
    error.set(impl_->index, reason);
    return false;
  }
  if (impl_->index_bytes != 0 &&
      (info.st_size != impl_->index_bytes || info.st_mtim.tv_sec != impl_->index_modified.tv_sec ||
       info.st_mtim.tv_nsec != impl_->index_modified.tv_nsec)) {
    error.set(impl_->index,
              "changed since it was first read (size or time); restart to replay the new "
              "recording");
    return false;
  }
  start_replay();
  return true;
}

void RecordedSource::close() {
  open_ = false;  // the index and the staging stay for reopen()
}

PnmError RecordedSource::read_image(const char* name, std::uint8_t* staging) {
  Impl& impl = *impl_;
  const int length = std::snprintf(impl.path, sizeof impl.path, "%s/%s", impl.directory, name);
  if (length < 0 || static_cast<std::size_t>(length) >= sizeof impl.path)
    return PnmError::kRead;  // checked at open(); kept so a bug cannot read the wrong file
  const int fd = ::open(impl.path, O_RDONLY | O_CLOEXEC);
  if (fd < 0)
    return PnmError::kRead;
  const ImageFormat& format = config_.format;
  const std::size_t image_bytes = format.bytes();
  auto finish = [fd](PnmError result) {
    ::close(fd);
    return result;
  };
  struct stat info {};
  if (::fstat(fd, &info) != 0 || !S_ISREG(info.st_mode) || info.st_size < 0)
    return finish(PnmError::kRead);
  const auto file_bytes = static_cast<std::uint64_t>(info.st_size);
  const std::size_t header_window =
      file_bytes < kPnmMaxHeaderBytes ? static_cast<std::size_t>(file_bytes) : kPnmMaxHeaderBytes;
  std::size_t got = 0;
  if (!pread_all(fd, impl.header, header_window, 0, got))
    return finish(PnmError::kRead);
  PnmHeader header;
  PnmError result = parse_pnm_header(std::span<const std::uint8_t>(impl.header, got), header);
  if (result == PnmError::kTruncated && got == kPnmMaxHeaderBytes)
    result = PnmError::kBadHeader;  // the file goes on: the header is just too long
  if (result == PnmError::kNone)
    result = check_pnm_header(header, format);
  if (result != PnmError::kNone)
    return finish(result);
  const std::uint64_t expected = static_cast<std::uint64_t>(header.header_bytes) + image_bytes;
  if (file_bytes < expected)
    return finish(PnmError::kTruncated);
  if (file_bytes > expected)
    return finish(PnmError::kTrailingData);
  if (!pread_all(fd, staging, image_bytes, static_cast<off_t>(header.header_bytes), got))
    return finish(PnmError::kRead);
  if (got != image_bytes)
    return finish(PnmError::kTruncated);  // shrank after fstat()
  if (format.format == PixelFormat::kBgr8)
    swap_red_blue(staging, static_cast<std::size_t>(format.width) * format.height);
  return finish(PnmError::kNone);
}

GrabResult RecordedSource::grab(StereoFrame& out) {
  if (!open_)
    return {GrabStatus::kError, GrabError::kNotOpen};
  if (!out.left.matches(config_.format) || !out.right.matches(config_.format))
    return {GrabStatus::kError, GrabError::kSlotMismatch};
  if (position_ == impl_->pairs) {
    if (!config_.loop)
      return {GrabStatus::kEnd, GrabError::kNone};
    position_ = 0;
    ++lap_;
  }
  const std::size_t i = position_++;
  const std::uint64_t sequence = sequence_++;
  const ImageFormat& f = config_.format;
  std::uint8_t* staging[2] = {impl_->staging.get(), impl_->staging.get() + f.bytes()};
  for (std::size_t side = 0; side < 2; ++side) {
    const char* name = impl_->names.get() + impl_->name_offsets[2 * i + side];
    const PnmError reason = read_image(name, staging[side]);
    if (reason == PnmError::kNone)
      continue;
    ++errors_[static_cast<std::size_t>(reason)];
    last_error_ = reason;
    ++counters_.dropped;
    const GrabError why = grab_error_for(reason);
    ++(why == GrabError::kRead           ? counters_.read_errors
       : why == GrabError::kSizeMismatch ? counters_.size_errors
                                         : counters_.decode_errors);
    return {GrabStatus::kError, why};
  }
  copy_into(staging[0], f.stride(), f.width, f.height, f.format, out.left);
  copy_into(staging[1], f.stride(), f.width, f.height, f.format, out.right);
  out.timestamp = impl_->timestamps[i] + static_cast<rcs::Nanos>(lap_) * impl_->lap_period;
  out.sequence = sequence;
  ++counters_.frames;
  return {GrabStatus::kFrame, GrabError::kNone};
}

}  // namespace traverse::drivers::camera
