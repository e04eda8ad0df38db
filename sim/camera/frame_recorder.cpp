#include "sim/camera/frame_recorder.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "drivers/camera/pnm.hpp"

namespace traverse::sim {

FrameRecorder::~FrameRecorder() {
  close();
}

bool FrameRecorder::open(const std::string& directory, std::string& error) {
  close();
  if (directory.empty() || directory.size() + 32 >= kPathMax) {
    error = directory + ": directory name empty or too long";
    return false;
  }
  if (::mkdir(directory.c_str(), 0755) != 0 && errno != EEXIST) {
    error = directory + ": cannot create directory: " + std::strerror(errno);
    return false;
  }
  const std::string index = directory + "/timestamps.txt";
  index_fd_ = ::open(index.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (index_fd_ < 0) {
    error = index + ": cannot create: " + std::strerror(errno);
    return false;
  }
  static constexpr char kHeader[] = "# traverse simulator stereo recording (sim/camera)\n";
  if (::write(index_fd_, kHeader, sizeof kHeader - 1) != static_cast<ssize_t>(sizeof kHeader - 1)) {
    error = index + ": cannot write: " + std::strerror(errno);
    close();
    return false;
  }
  std::snprintf(directory_, kPathMax, "%s", directory.c_str());
  pairs_ = 0;
  have_last_ = false;
  return true;
}

bool FrameRecorder::record(const drivers::camera::StereoFrame& frame) {
  if (index_fd_ < 0 || frame.timestamp < 0 || (have_last_ && frame.timestamp <= last_timestamp_))
    return false;
  char left[32], right[32], path[kPathMax + 32], line[128];
  std::snprintf(left, sizeof left, "left_%06llu.ppm", static_cast<unsigned long long>(pairs_));
  std::snprintf(right, sizeof right, "right_%06llu.ppm", static_cast<unsigned long long>(pairs_));
  std::snprintf(path, sizeof path, "%s/%s", directory_, left);
  if (!drivers::camera::write_pnm(path, frame.left).ok)
    return false;
  std::snprintf(path, sizeof path, "%s/%s", directory_, right);
  if (!drivers::camera::write_pnm(path, frame.right).ok)
    return false;
  const long long seconds = frame.timestamp / 1'000'000'000;
  const long long nanos = frame.timestamp % 1'000'000'000;
  const int n =
      std::snprintf(line, sizeof line, "%lld.%09lld %s %s\n", seconds, nanos, left, right);
  if (n <= 0 || ::write(index_fd_, line, static_cast<std::size_t>(n)) != n)
    return false;
  last_timestamp_ = frame.timestamp;
  have_last_ = true;
  ++pairs_;
  return true;
}

void FrameRecorder::close() {
  if (index_fd_ >= 0)
    ::close(index_fd_);
  index_fd_ = -1;
}

}  // namespace traverse::sim
