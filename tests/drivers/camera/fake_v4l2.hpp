// An in-process model of the kernel's V4L2 capture queue, behind the V4l2Device interface, for
// the streaming source's tests (the build machines have no /dev/video and cannot load vivid).
// It keeps the rules a real driver (videobuf2) enforces, so a source that breaks one fails here
// as it would on the robot:
// - QUERYCAP reports capture and streaming (or what a test sets); S_FMT adjusts an unsupported
//   size or pixel format to a supported one rather than failing, and answers with bytesperline
//   (optionally padded) and sizeimage; S_FMT and REQBUFS while buffers exist or while streaming
//   are EBUSY; REQBUFS 0 while buffers are mapped is EBUSY; G_PARM/S_PARM set 1..30 fps when the
//   camera has V4L2_CAP_TIMEPERFRAME.
// - Buffers move dequeued (the application's) -> QBUF -> queued -> a frame is exposed -> done ->
//   DQBUF -> dequeued. QBUF of a buffer that is not the application's is EINVAL; DQBUF before
//   STREAMON is EINVAL; DQBUF with nothing done is EAGAIN on an O_NONBLOCK file (the model refuses
//   to block: it counts blocking_dequeues and answers EAGAIN); STREAMOFF returns every buffer to
//   the application. A frame exposed while no buffer is queued is lost and its sequence number
//   skipped, as a driver does.
// - Unplugged: every call on an open file is ENODEV, and open() of the path is ENOENT; plugged in
//   again it is a new instance.
// Calls from the capture thread and expose() from the test's thread are serialised by a mutex.
// The model's own memory (buffers, file table) is taken at the first open and REQBUFS and reused
// later, so that, as with the kernel, whose buffers are not the process's heap, a source reopened
// after start-up can be checked allocation-free through it.
#pragma once

#include <fcntl.h>
#include <linux/videodev2.h>
#include <sys/mman.h>

#include <cerrno>
#include <cstdint>
#include <cstring>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "drivers/camera/v4l2_device.hpp"
#include "firmware_like/rcs/time.hpp"

namespace traverse::drivers::camera::fake {

constexpr std::uint32_t kOffsetStride = 1u << 20;  // mmap offset of buffer i: i << 20

struct CameraModel {
  std::uint32_t capabilities = V4L2_CAP_VIDEO_CAPTURE | V4L2_CAP_STREAMING;
  std::vector<std::uint32_t> pixel_formats{V4L2_PIX_FMT_YUYV, V4L2_PIX_FMT_GREY};
  std::vector<std::pair<std::uint32_t, std::uint32_t>> sizes{{64, 48}, {32, 24}};
  std::uint32_t row_padding = 0;  // bytes added to every row (drivers align rows)
  bool frame_rate_settable = true;
  std::uint32_t max_buffers = 8;
  std::uint32_t timestamp_flags = V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC | V4L2_BUF_FLAG_TSTAMP_SRC_SOE;
};

class Camera {
 public:
  explicit Camera(CameraModel model) : model_(std::move(model)) {}

  // The sensor exposes a frame at `t_ns`: `fill(bytes, stride, width, height, fourcc)` writes its
  // pixels into the first queued buffer, which moves to done. False when no buffer was queued (the
  // frame is lost) or the camera is not streaming.
  bool expose(rcs::Nanos t_ns,
              const std::function<void(std::uint8_t*, std::uint32_t, std::uint32_t, std::uint32_t,
                                       std::uint32_t)>& fill,
              bool error_flag = false) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!streaming_ || unplugged_)
      return false;
    const std::uint32_t sequence = sequence_++;
    if (queued_.empty()) {
      ++lost_;
      return false;
    }
    const std::uint32_t index = queued_.front();
    queued_.erase(queued_.begin());
    Slot& s = slots_[index];
    fill(s.memory.data(), bytesperline_, width_, height_, pixelformat_);
    s.state = State::kDone;
    s.bytesused = sizeimage_;
    s.sequence = sequence;
    s.time_ns = t_ns;
    s.error = error_flag;
    done_.push_back(index);
    return true;
  }
  void unplug() {
    std::lock_guard<std::mutex> lock(mutex_);
    unplugged_ = true;
  }
  // Plugged in again: a new device instance, as the kernel makes one (no buffers, not streaming).
  // Files of the old instance must have been closed.
  void replug() {
    std::lock_guard<std::mutex> lock(mutex_);
    unplugged_ = false;
    streaming_ = false;
    count_ = 0;
    queued_.clear();
    done_.clear();
    mapped_ = 0;
    sequence_ = 0;
  }

  template <class Fn>
  auto locked(Fn&& fn) const {
    std::lock_guard<std::mutex> lock(mutex_);
    return fn();
  }

  // Observations for the tests.
  std::uint64_t lost() const {
    return locked([&] { return lost_; });
  }
  std::uint64_t blocking_dequeues() const {
    return locked([&] { return blocking_dequeues_; });
  }
  int mapped() const {
    return locked([&] { return mapped_; });
  }
  bool streaming() const {
    return locked([&] { return streaming_; });
  }
  std::size_t buffers() const {
    return locked([&] { return count_; });
  }
  std::uint32_t fps() const {
    return locked([&] { return fps_; });
  }
  std::uint32_t bytesperline() const {
    return locked([&] { return bytesperline_; });
  }
  int open_files() const {
    return locked([&] { return open_files_; });
  }
  int last_open_flags() const {
    return locked([&] { return last_open_flags_; });
  }
  std::size_t queued() const {
    return locked([&] { return queued_.size(); });
  }

 private:
  friend class Device;
  enum class State { kDequeued, kQueued, kDone };
  struct Slot {
    std::vector<std::uint8_t> memory;
    State state = State::kDequeued;
    std::uint32_t bytesused = 0;
    std::uint32_t sequence = 0;
    rcs::Nanos time_ns = 0;
    bool error = false;
    int mappings = 0;
  };

  int fail(int error) {
    errno = error;
    return -1;
  }

  int ioctl(int flags, unsigned long request, void* arg) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (unplugged_)
      return fail(ENODEV);
    switch (request) {
      case VIDIOC_QUERYCAP: {
        auto* cap = static_cast<v4l2_capability*>(arg);
        *cap = v4l2_capability{};
        std::strncpy(reinterpret_cast<char*>(cap->driver), "fake", sizeof cap->driver - 1);
        cap->capabilities = model_.capabilities | V4L2_CAP_DEVICE_CAPS;
        cap->device_caps = model_.capabilities;
        return 0;
      }
      case VIDIOC_G_FMT:
      case VIDIOC_S_FMT: {
        auto* f = static_cast<v4l2_format*>(arg);
        if (f->type != V4L2_BUF_TYPE_VIDEO_CAPTURE)
          return fail(EINVAL);
        if (request == VIDIOC_S_FMT) {
          if (count_ != 0 || streaming_)
            return fail(EBUSY);
          bool size_ok = false, format_ok = false;
          for (const auto& [w, h] : model_.sizes)
            size_ok = size_ok || (w == f->fmt.pix.width && h == f->fmt.pix.height);
          for (std::uint32_t p : model_.pixel_formats)
            format_ok = format_ok || p == f->fmt.pix.pixelformat;
          width_ = size_ok ? f->fmt.pix.width : model_.sizes.front().first;
          height_ = size_ok ? f->fmt.pix.height : model_.sizes.front().second;
          pixelformat_ = format_ok ? f->fmt.pix.pixelformat : model_.pixel_formats.front();
          const std::uint32_t bpp = pixelformat_ == V4L2_PIX_FMT_YUYV ? 2 : 1;
          bytesperline_ = width_ * bpp + model_.row_padding;
          sizeimage_ = bytesperline_ * height_;
        }
        f->fmt.pix.width = width_;
        f->fmt.pix.height = height_;
        f->fmt.pix.pixelformat = pixelformat_;
        f->fmt.pix.field = V4L2_FIELD_NONE;
        f->fmt.pix.bytesperline = bytesperline_;
        f->fmt.pix.sizeimage = sizeimage_;
        return 0;
      }
      case VIDIOC_G_PARM:
      case VIDIOC_S_PARM: {
        auto* p = static_cast<v4l2_streamparm*>(arg);
        if (p->type != V4L2_BUF_TYPE_VIDEO_CAPTURE)
          return fail(EINVAL);
        if (request == VIDIOC_S_PARM) {
          if (!model_.frame_rate_settable)
            return fail(ENOTTY);
          const v4l2_fract t = p->parm.capture.timeperframe;
          if (t.numerator != 0 && t.denominator != 0) {
            const std::uint32_t want = t.denominator / t.numerator;
            fps_ = want < 1 ? 1 : (want > 30 ? 30 : want);
          }
        }
        p->parm.capture = v4l2_captureparm{};
        p->parm.capture.capability = model_.frame_rate_settable ? V4L2_CAP_TIMEPERFRAME : 0;
        p->parm.capture.timeperframe = v4l2_fract{1, fps_};
        return 0;
      }
      case VIDIOC_REQBUFS: {
        auto* r = static_cast<v4l2_requestbuffers*>(arg);
        if (r->type != V4L2_BUF_TYPE_VIDEO_CAPTURE || r->memory != V4L2_MEMORY_MMAP)
          return fail(EINVAL);
        if (streaming_)
          return fail(EBUSY);
        if (mapped_ > 0)
          return fail(EBUSY);
        count_ = 0;
        queued_.clear();
        done_.clear();
        if (r->count == 0)
          return 0;
        r->count =
            r->count < 2 ? 2 : (r->count > model_.max_buffers ? model_.max_buffers : r->count);
        if (slots_.size() < r->count)
          slots_.resize(r->count);
        count_ = r->count;
        for (std::size_t i = 0; i < count_; ++i) {
          std::vector<std::uint8_t> memory = std::move(slots_[i].memory);
          memory.assign(sizeimage_, 0);  // in the old storage when it is large enough
          slots_[i] = Slot{};
          slots_[i].memory = std::move(memory);
        }
        return 0;
      }
      case VIDIOC_QUERYBUF:
      case VIDIOC_QBUF:
      case VIDIOC_DQBUF: {
        auto* b = static_cast<v4l2_buffer*>(arg);
        if (b->type != V4L2_BUF_TYPE_VIDEO_CAPTURE || b->memory != V4L2_MEMORY_MMAP)
          return fail(EINVAL);
        if (request == VIDIOC_DQBUF) {
          if (!streaming_)
            return fail(EINVAL);
          if (done_.empty()) {
            if ((flags & O_NONBLOCK) == 0)
              ++blocking_dequeues_;
            return fail(EAGAIN);
          }
          b->index = done_.front();
          done_.erase(done_.begin());
        } else if (b->index >= count_) {
          return fail(EINVAL);
        }
        Slot& s = slots_[b->index];
        if (request == VIDIOC_QBUF) {
          if (s.state != State::kDequeued)
            return fail(EINVAL);
          s.state = State::kQueued;
          queued_.push_back(b->index);
        } else if (request == VIDIOC_DQBUF) {
          s.state = State::kDequeued;
        }
        b->length = static_cast<std::uint32_t>(s.memory.size());
        b->m.offset = b->index * kOffsetStride;
        b->bytesused = request == VIDIOC_DQBUF ? s.bytesused : 0;
        b->sequence = s.sequence;
        b->flags = model_.timestamp_flags | (s.error ? V4L2_BUF_FLAG_ERROR : 0) |
                   (s.state == State::kQueued ? V4L2_BUF_FLAG_QUEUED : 0);
        b->timestamp.tv_sec = static_cast<decltype(b->timestamp.tv_sec)>(s.time_ns / 1000000000);
        b->timestamp.tv_usec =
            static_cast<decltype(b->timestamp.tv_usec)>((s.time_ns % 1000000000) / 1000);
        return 0;
      }
      case VIDIOC_STREAMON:
      case VIDIOC_STREAMOFF: {
        if (*static_cast<int*>(arg) != V4L2_BUF_TYPE_VIDEO_CAPTURE)
          return fail(EINVAL);
        if (request == VIDIOC_STREAMON) {
          if (count_ == 0)
            return fail(EINVAL);
          streaming_ = true;
        } else {
          streaming_ = false;
          queued_.clear();
          done_.clear();
          for (std::size_t i = 0; i < count_; ++i)
            slots_[i].state = State::kDequeued;
        }
        return 0;
      }
      default:
        return fail(ENOTTY);
    }
  }

  void* mmap(std::size_t length, off_t offset) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (unplugged_) {
      errno = ENODEV;
      return MAP_FAILED;
    }
    const auto index = static_cast<std::size_t>(offset) / kOffsetStride;
    if (static_cast<std::size_t>(offset) % kOffsetStride != 0 || index >= count_ ||
        length != slots_[index].memory.size()) {
      errno = EINVAL;
      return MAP_FAILED;
    }
    ++slots_[index].mappings;
    ++mapped_;
    return slots_[index].memory.data();
  }

  int munmap(void* address) {
    std::lock_guard<std::mutex> lock(mutex_);
    for (Slot& s : slots_) {
      if (s.memory.data() == address && s.mappings > 0) {
        --s.mappings;
        --mapped_;
        return 0;
      }
    }
    errno = EINVAL;
    return -1;
  }

  // The file is closed: the queue stops; mapped buffers stay alive until unmapped.
  void release() {
    std::lock_guard<std::mutex> lock(mutex_);
    streaming_ = false;
    queued_.clear();
    done_.clear();
    --open_files_;
  }

  CameraModel model_;
  mutable std::mutex mutex_;
  bool unplugged_ = false;
  bool streaming_ = false;
  std::uint32_t width_ = 0, height_ = 0, pixelformat_ = 0, bytesperline_ = 0, sizeimage_ = 0;
  std::uint32_t fps_ = 30;
  std::vector<Slot> slots_;  // the first count_ are the driver's buffers, the rest kept for later
  std::size_t count_ = 0;
  std::vector<std::uint32_t> queued_;
  std::vector<std::uint32_t> done_;
  std::uint32_t sequence_ = 0;
  std::uint64_t lost_ = 0;
  std::uint64_t blocking_dequeues_ = 0;
  int mapped_ = 0;
  int open_files_ = 0;
  int last_open_flags_ = 0;
};

// Paths to cameras, and file descriptors to the camera and flags they were opened with.
class Device final : public V4l2Device {
 public:
  Camera& add(const std::string& path, CameraModel model = {}) {
    entries_.push_back({path, std::make_unique<Camera>(std::move(model))});
    // Done and queued lists never grow past the buffer count: reserve so DQBUF and QBUF do not
    // allocate (the source's grab is checked allocation-free through this model).
    entries_.back().camera->queued_.reserve(64);
    entries_.back().camera->done_.reserve(64);
    files_.reserve(16);
    return *entries_.back().camera;
  }

  int open(const char* path, int flags) override {
    std::lock_guard<std::mutex> lock(mutex_);
    for (auto& e : entries_) {
      if (e.path != path)
        continue;
      {
        std::lock_guard<std::mutex> camera_lock(e.camera->mutex_);
        if (e.camera->unplugged_) {
          errno = ENOENT;
          return -1;
        }
        ++e.camera->open_files_;
        e.camera->last_open_flags_ = flags;
      }
      const int fd = next_fd_++;
      files_.push_back({fd, flags, e.camera.get()});
      return fd;
    }
    errno = ENOENT;
    return -1;
  }
  int close(int fd) override {
    Camera* camera = take(fd);
    if (camera == nullptr) {
      errno = EBADF;
      return -1;
    }
    camera->release();
    return 0;
  }
  int ioctl(int fd, unsigned long request, void* argument) override {
    int flags = 0;
    Camera* camera = find(fd, flags);
    if (camera == nullptr) {
      errno = EBADF;
      return -1;
    }
    return camera->ioctl(flags, request, argument);
  }
  void* mmap(std::size_t length, int, int flags, int fd, off_t offset) override {
    int open_flags = 0;
    Camera* camera = find(fd, open_flags);
    if (camera == nullptr || (flags & MAP_SHARED) == 0) {
      errno = camera == nullptr ? EBADF : EINVAL;
      return MAP_FAILED;
    }
    return camera->mmap(length, offset);
  }
  int munmap(void* address, std::size_t) override {
    std::lock_guard<std::mutex> lock(mutex_);
    for (auto& e : entries_) {
      if (e.camera->munmap(address) == 0)
        return 0;
    }
    errno = EINVAL;
    return -1;
  }

 private:
  struct Entry {
    std::string path;
    std::unique_ptr<Camera> camera;
  };
  struct File {
    int fd;
    int flags;
    Camera* camera;
  };
  Camera* find(int fd, int& flags) {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const File& f : files_) {
      if (f.fd == fd) {
        flags = f.flags;
        return f.camera;
      }
    }
    return nullptr;
  }
  Camera* take(int fd) {
    std::lock_guard<std::mutex> lock(mutex_);
    for (std::size_t i = 0; i < files_.size(); ++i) {
      if (files_[i].fd == fd) {
        Camera* camera = files_[i].camera;
        files_.erase(files_.begin() + static_cast<std::ptrdiff_t>(i));
        return camera;
      }
    }
    return nullptr;
  }

  std::mutex mutex_;
  std::vector<Entry> entries_;
  std::vector<File> files_;
  int next_fd_ = 100;
};

}  // namespace traverse::drivers::camera::fake
