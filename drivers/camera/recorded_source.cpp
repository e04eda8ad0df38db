// Recorded stereo source (recorded_source.hpp). Files are read with POSIX calls into one buffer
// sized at open() for the largest listed image and decoded with cv::imdecode. Decoding allocates
// per image (OpenCV's decoder object, libpng's state and the decoded Mat): it is I/O on a
// replay/tool path at the recording's rate. The copy into the preallocated slot is what a cycle
// sees, and that copy never allocates.
#include "drivers/camera/recorded_source.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <filesystem>
#include <opencv2/core.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <vector>

#include "drivers/camera/recorded_index.hpp"

namespace traverse::drivers::camera {

struct RecordedSource::Impl {
  std::vector<RecordedPair> pairs;
  std::vector<std::string> left_paths;  // full paths, built once
  std::vector<std::string> right_paths;
  std::vector<std::uint8_t> file;  // capacity: the largest listed image; never grows
  cv::Mat left;                    // the last decoded images
  cv::Mat right;
  rcs::Nanos lap_period = 0;
};

namespace {

// Reads a whole file into `buffer` without growing it. False when unreadable or larger than the
// buffer's capacity (the file changed since open()).
bool read_file(const std::string& path, std::vector<std::uint8_t>& buffer) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0)
    return false;
  buffer.resize(buffer.capacity());  // within capacity: no allocation
  std::size_t used = 0;
  bool ok = true;
  while (true) {
    if (used == buffer.size()) {  // full: one more byte means the file grew
      std::uint8_t probe = 0;
      ok = ::read(fd, &probe, 1) == 0;
      break;
    }
    const ssize_t n = ::read(fd, buffer.data() + used, buffer.size() - used);
    if (n < 0) {
      ok = false;
      break;
    }
    if (n == 0)
      break;
    used += static_cast<std::size_t>(n);
  }
  ::close(fd);
  buffer.resize(used);
  return ok && used > 0;
}

int cv_type(PixelFormat format) {
  return format == PixelFormat::kGrey8 ? CV_8UC1 : CV_8UC3;
}

}  // namespace

RecordedSource::RecordedSource(RecordedSourceConfig config) : config_(std::move(config)) {}
RecordedSource::~RecordedSource() = default;

std::size_t RecordedSource::pair_count() const {
  return impl_ ? impl_->pairs.size() : 0;
}

bool RecordedSource::open(OpenError& error) {
  close();
  cv::setNumThreads(0);  // the executive owns every thread (DESIGN.md section 3)
  if (!config_.format.valid()) {
    error = OpenError{config_.directory, 0,
                      "invalid image size " + std::to_string(config_.format.width) + "x" +
                          std::to_string(config_.format.height)};
    return false;
  }
  auto impl = std::make_unique<Impl>();
  std::size_t max_bytes = 0;
  if (!load_recorded_index(config_.directory, impl->pairs, max_bytes, error))
    return false;
  namespace fs = std::filesystem;
  for (const RecordedPair& pair : impl->pairs) {
    impl->left_paths.push_back((fs::path(config_.directory) / pair.left).string());
    impl->right_paths.push_back((fs::path(config_.directory) / pair.right).string());
  }
  impl->file.reserve(max_bytes);
  // A lap lasts the recording's span plus one mean frame gap, so looped time keeps increasing.
  const std::size_t n = impl->pairs.size();
  const rcs::Nanos span = impl->pairs.back().timestamp - impl->pairs.front().timestamp;
  impl->lap_period =
      n > 1 ? span + span / static_cast<rcs::Nanos>(n - 1) : 100 * rcs::kNanosPerMilli;
  impl_ = std::move(impl);
  counters_ = FrameCounters{};
  position_ = 0;
  lap_ = 0;
  sequence_ = 0;
  return true;
}

void RecordedSource::close() {
  impl_.reset();
}

GrabResult RecordedSource::grab(StereoFrame& out) {
  if (!impl_)
    return {GrabStatus::kError, GrabError::kNotOpen};
  if (!out.left.matches(config_.format) || !out.right.matches(config_.format))
    return {GrabStatus::kError, GrabError::kSlotMismatch};
  if (position_ == impl_->pairs.size()) {
    if (!config_.loop)
      return {GrabStatus::kEnd, GrabError::kNone};
    position_ = 0;
    ++lap_;
  }
  const std::size_t i = position_++;
  const std::uint64_t sequence = sequence_++;
  auto drop = [&](GrabError why, std::uint64_t& counter) {
    ++counter;
    ++counters_.dropped;
    return GrabResult{GrabStatus::kError, why};
  };
  const int flags =
      config_.format.format == PixelFormat::kGrey8 ? cv::IMREAD_GRAYSCALE : cv::IMREAD_COLOR;
  cv::Mat* targets[2] = {&impl_->left, &impl_->right};
  const std::string* paths[2] = {&impl_->left_paths[i], &impl_->right_paths[i]};
  for (int side = 0; side < 2; ++side) {
    if (!read_file(*paths[side], impl_->file))
      return drop(GrabError::kRead, counters_.read_errors);
    const cv::Mat encoded(1, static_cast<int>(impl_->file.size()), CV_8UC1, impl_->file.data());
    // Not decoded into a preallocated Mat: when no decoder knows the bytes or the header is bad,
    // OpenCV 4.6 returns without touching the destination, so a reused Mat would pass off the
    // previous image as this one. An empty destination makes every failure visible.
    targets[side]->release();
    cv::imdecode(encoded, flags | cv::IMREAD_IGNORE_ORIENTATION, targets[side]);
    if (targets[side]->empty())
      return drop(GrabError::kDecode, counters_.decode_errors);
    if (targets[side]->cols != config_.format.width ||
        targets[side]->rows != config_.format.height ||
        targets[side]->type() != cv_type(config_.format.format))
      return drop(GrabError::kSizeMismatch, counters_.size_errors);
  }
  const PixelFormat pf = config_.format.format;
  const ImageFormat& f = config_.format;
  copy_into(impl_->left.data, static_cast<int>(impl_->left.step[0]), f.width, f.height, pf,
            out.left);
  copy_into(impl_->right.data, static_cast<int>(impl_->right.step[0]), f.width, f.height, pf,
            out.right);
  out.timestamp = impl_->pairs[i].timestamp + static_cast<rcs::Nanos>(lap_) * impl_->lap_period;
  out.sequence = sequence;
  ++counters_.frames;
  return {GrabStatus::kFrame, GrabError::kNone};
}

}  // namespace traverse::drivers::camera
