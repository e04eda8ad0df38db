// V4L2 memory-mapped streaming of a stereo pair (v4l2_stream_source.hpp).
#include "drivers/camera/v4l2_stream_source.hpp"
#include "firmware_like/rcs/clock.hpp"

#include <fcntl.h>
#include <linux/videodev2.h>
#include <sys/mman.h>
#include <time.h>

#include <cerrno>
#include <cstdarg>
#include <cstdio>
#include <cstring>

namespace traverse::drivers::camera {
namespace {

std::uint32_t fourcc_of(CameraPixels pixels) {
  return pixels == CameraPixels::kYuyv ? V4L2_PIX_FMT_YUYV : V4L2_PIX_FMT_GREY;
}

// The four characters of a V4L2 pixel format code, into `text` (5 bytes).
const char* fourcc_text(std::uint32_t fourcc, char* text) {
  for (int i = 0; i < 4; ++i) {
    const char c = static_cast<char>((fourcc >> (8 * i)) & 0xff);
    text[i] = c >= 32 && c < 127 ? c : '?';
  }
  text[4] = '\0';
  return text;
}

// Appends printf-style to the NUL-terminated text in `buffer` (truncating at its end).
void append(char* buffer, std::size_t bytes, const char* text_format, ...)
    __attribute__((format(printf, 3, 4)));
void append(char* buffer, std::size_t bytes, const char* text_format, ...) {
  const std::size_t used = std::strlen(buffer);
  if (used + 1 >= bytes)
    return;
  std::va_list values;
  va_start(values, text_format);
  std::vsnprintf(buffer + used, bytes - used, text_format, values);
  va_end(values);
}

// The buffer's exposure time on CLOCK_MONOTONIC when the driver says that is its clock (UVC and
// most capture drivers since Linux 3.10); otherwise the dequeue time, which is later than the
// exposure by the unknown transfer delay, counted so the operator can tell.
rcs::Nanos exposure_time(const v4l2_buffer& b, std::uint64_t& dequeue_stamped) {
  if ((b.flags & V4L2_BUF_FLAG_TIMESTAMP_MASK) == V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC)
    return static_cast<rcs::Nanos>(b.timestamp.tv_sec) * rcs::kNanosPerSecond +
           static_cast<rcs::Nanos>(b.timestamp.tv_usec) * 1000;
  ++dequeue_stamped;
  return rcs::steady_now();
}

}  // namespace

V4l2StreamSource::V4l2StreamSource(V4l2StreamConfig config, V4l2Device& device)
    : config_(std::move(config)), device_(&device) {
  cameras_[0].eye = "left";
  cameras_[0].device = config_.left_device;
  cameras_[1].eye = "right";
  cameras_[1].device = config_.right_device;
}

V4l2StreamSource::~V4l2StreamSource() {
  close();
}

void V4l2StreamSource::note_error(const Camera& camera, const char* call, int error_number) {
  std::snprintf(last_error_, sizeof last_error_, "%s: %s camera: %s: %s", camera.device.c_str(),
                camera.eye, call, std::strerror(error_number));
}

// Every failure text starts "left camera: " and is formatted in place: nothing allocates, so the
// capture thread's reopen after an unplugged camera costs no heap.
bool V4l2StreamSource::open_camera(Camera& camera, char* reason, std::size_t bytes) {
  const int prefix = std::snprintf(reason, bytes, "%s camera: ", camera.eye);
  const std::size_t used =
      prefix > 0 && static_cast<std::size_t>(prefix) < bytes ? static_cast<std::size_t>(prefix) : 0;
  if (camera_steps(camera, reason + used, bytes - used))
    return true;
  close_camera(camera);
  return false;
}

bool V4l2StreamSource::camera_steps(Camera& camera, char* reason, std::size_t bytes) {
  auto call_failed = [&](const char* call) {
    return refuse(reason, bytes, "%s: %s", call, std::strerror(errno));
  };

  camera.fd = device_->open(camera.device.c_str(), O_RDWR | O_NONBLOCK | O_CLOEXEC);
  if (camera.fd < 0)
    return refuse(reason, bytes, "cannot open: %s", std::strerror(errno));

  v4l2_capability cap{};
  if (device_->ioctl(camera.fd, VIDIOC_QUERYCAP, &cap) < 0)
    return refuse(reason, bytes, "not a V4L2 device (VIDIOC_QUERYCAP: %s)", std::strerror(errno));
  const std::uint32_t caps =
      (cap.capabilities & V4L2_CAP_DEVICE_CAPS) != 0 ? cap.device_caps : cap.capabilities;
  if ((caps & V4L2_CAP_VIDEO_CAPTURE) == 0)
    return refuse(reason, bytes, "%s",
                  "not a video capture device (a metadata or output node of the camera?)");
  if ((caps & V4L2_CAP_STREAMING) == 0)
    return refuse(reason, bytes, "%s", "cannot stream (no V4L2_CAP_STREAMING)");

  const ImageFormat& want = config_.format;
  v4l2_format fmt{};
  fmt.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  fmt.fmt.pix.width = static_cast<std::uint32_t>(want.width);
  fmt.fmt.pix.height = static_cast<std::uint32_t>(want.height);
  fmt.fmt.pix.pixelformat = fourcc_of(config_.camera_pixels);
  fmt.fmt.pix.field = V4L2_FIELD_NONE;
  if (device_->ioctl(camera.fd, VIDIOC_S_FMT, &fmt) < 0)
    return call_failed("VIDIOC_S_FMT");
  // The driver answers with what it will really send, which may differ from what was asked.
  if (static_cast<int>(fmt.fmt.pix.width) != want.width ||
      static_cast<int>(fmt.fmt.pix.height) != want.height ||
      fmt.fmt.pix.pixelformat != fourcc_of(config_.camera_pixels)) {
    char fourcc[5];
    return refuse(
        reason, bytes, "asked for %dx%d %s, device gives %ux%u %s", want.width, want.height,
        to_string(config_.camera_pixels), static_cast<unsigned>(fmt.fmt.pix.width),
        static_cast<unsigned>(fmt.fmt.pix.height), fourcc_text(fmt.fmt.pix.pixelformat, fourcc));
  }
  const int packed = want.width * camera_bytes_per_pixel(config_.camera_pixels);
  camera.stride =
      fmt.fmt.pix.bytesperline != 0 ? static_cast<int>(fmt.fmt.pix.bytesperline) : packed;
  if (camera.stride < packed)
    return refuse(reason, bytes, "driver reports %d bytes per row, under the %d of the image",
                  camera.stride, packed);
  camera.image_bytes = static_cast<std::size_t>(camera.stride) * want.height;
  if (fmt.fmt.pix.sizeimage != 0 && fmt.fmt.pix.sizeimage < camera.image_bytes)
    return refuse(reason, bytes, "driver reports an image of %u bytes, under the %zu of its rows",
                  static_cast<unsigned>(fmt.fmt.pix.sizeimage), camera.image_bytes);

  v4l2_streamparm parm{};
  parm.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  camera.fps = 0.0;
  if (device_->ioctl(camera.fd, VIDIOC_G_PARM, &parm) == 0 &&
      (parm.parm.capture.capability & V4L2_CAP_TIMEPERFRAME) != 0) {
    parm.parm.capture.timeperframe.numerator = 1;
    parm.parm.capture.timeperframe.denominator = static_cast<std::uint32_t>(config_.fps);
    if (device_->ioctl(camera.fd, VIDIOC_S_PARM, &parm) < 0)
      return call_failed("VIDIOC_S_PARM");
    const v4l2_fract& t = parm.parm.capture.timeperframe;
    camera.fps = t.numerator != 0 ? static_cast<double>(t.denominator) / t.numerator : 0.0;
    if (camera.fps != static_cast<double>(config_.fps))
      append(warnings_, sizeof warnings_, "%s: %s camera: asked for %d fps, runs at %f fps\n",
             camera.device.c_str(), camera.eye, config_.fps, camera.fps);
  } else {
    append(warnings_, sizeof warnings_,
           "%s: %s camera: cannot set its frame rate (no V4L2_CAP_TIMEPERFRAME); it runs at its "
           "own\n",
           camera.device.c_str(), camera.eye);
  }

  v4l2_requestbuffers request{};
  request.count = static_cast<std::uint32_t>(config_.buffers);
  request.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  request.memory = V4L2_MEMORY_MMAP;
  if (device_->ioctl(camera.fd, VIDIOC_REQBUFS, &request) < 0)
    return call_failed("VIDIOC_REQBUFS");
  camera.buffer_count = static_cast<int>(request.count);  // set first: close_camera frees them
  if (request.count < 2 || request.count > static_cast<std::uint32_t>(kMaxV4l2Buffers))
    return refuse(reason, bytes, "driver gives %u buffers; 2 to %d are needed",
                  static_cast<unsigned>(request.count), kMaxV4l2Buffers);
  for (int i = 0; i < camera.buffer_count; ++i) {
    v4l2_buffer b{};
    b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    b.memory = V4L2_MEMORY_MMAP;
    b.index = static_cast<std::uint32_t>(i);
    if (device_->ioctl(camera.fd, VIDIOC_QUERYBUF, &b) < 0)
      return call_failed("VIDIOC_QUERYBUF");
    if (b.length < camera.image_bytes)
      return refuse(reason, bytes, "buffer %d holds %u bytes, under the %zu of an image", i,
                    static_cast<unsigned>(b.length), camera.image_bytes);
    void* start = device_->mmap(b.length, PROT_READ | PROT_WRITE, MAP_SHARED, camera.fd,
                                static_cast<off_t>(b.m.offset));
    if (start == MAP_FAILED)
      return call_failed("mmap");
    camera.buffers[i] = Buffer{start, b.length};
  }
  for (int i = 0; i < camera.buffer_count; ++i) {
    if (!requeue(camera, i))
      return call_failed("VIDIOC_QBUF");
  }
  int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  if (device_->ioctl(camera.fd, VIDIOC_STREAMON, &type) < 0)
    return call_failed("VIDIOC_STREAMON");
  camera.streaming = true;
  camera.held = -1;
  camera.have_sequence = false;
  return true;
}

void V4l2StreamSource::close_camera(Camera& camera) {
  if (camera.fd < 0)
    return;
  // The kernel frees the buffers only once they are unmapped; the order matters.
  if (camera.streaming) {
    int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    device_->ioctl(camera.fd, VIDIOC_STREAMOFF, &type);
    camera.streaming = false;
  }
  for (int i = 0; i < camera.buffer_count && i < kMaxV4l2Buffers; ++i) {
    if (camera.buffers[i].start != nullptr)
      device_->munmap(camera.buffers[i].start, camera.buffers[i].length);
    camera.buffers[i] = Buffer{};
  }
  if (camera.buffer_count > 0) {
    v4l2_requestbuffers request{};
    request.count = 0;
    request.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    request.memory = V4L2_MEMORY_MMAP;
    device_->ioctl(camera.fd, VIDIOC_REQBUFS, &request);
  }
  camera.buffer_count = 0;
  camera.held = -1;
  device_->close(camera.fd);
  camera.fd = -1;
}

// Both cameras, into `reason` and `device` (the one at fault); what open() and reopen() share.
bool V4l2StreamSource::open_both(char* reason, std::size_t bytes, const char*& device) {
  close();
  device = config_.left_device.c_str();
  const ImageFormat& f = config_.format;
  if (!f.valid() || config_.fps <= 0 || config_.buffers < 2 || config_.buffers > kMaxV4l2Buffers) {
    std::snprintf(reason, bytes, "invalid image size, frame rate or buffer count (2 to %d)",
                  kMaxV4l2Buffers);
    return false;
  }
  if (config_.camera_pixels == CameraPixels::kYuyv && f.width % 2 != 0) {
    std::snprintf(reason, bytes, "%s", "YUYV needs an even image width");
    return false;
  }
  warnings_[0] = '\0';
  for (Camera& camera : cameras_) {
    if (!open_camera(camera, reason, bytes)) {
      device = camera.device.c_str();
      close();
      return false;
    }
  }
  double fps = cameras_[0].fps > 0.0 ? cameras_[0].fps : static_cast<double>(config_.fps);
  tolerance_ =
      config_.pair_tolerance > 0 ? config_.pair_tolerance : static_cast<rcs::Nanos>(0.5e9 / fps);
  counters_ = FrameCounters{};
  stream_ = V4l2StreamCounters{};
  last_error_[0] = '\0';
  open_ = true;
  return true;
}

bool V4l2StreamSource::open(OpenError& error) {
  char reason[kReasonBytes];
  const char* device = nullptr;
  if (open_both(reason, sizeof reason, device))
    return true;
  error = OpenError{device, 0, reason};
  return false;
}

bool V4l2StreamSource::reopen(ReopenError& error) {
  char reason[kReasonBytes];
  const char* device = nullptr;
  if (open_both(reason, sizeof reason, device))
    return true;
  error.set(device, reason);
  return false;
}

void V4l2StreamSource::close() {
  open_ = false;
  close_camera(cameras_[0]);
  close_camera(cameras_[1]);
}

bool V4l2StreamSource::requeue(Camera& camera, int index) {
  v4l2_buffer b{};
  b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  b.memory = V4L2_MEMORY_MMAP;
  b.index = static_cast<std::uint32_t>(index);
  if (device_->ioctl(camera.fd, VIDIOC_QBUF, &b) < 0) {
    note_error(camera, "VIDIOC_QBUF", errno);
    return false;
  }
  return true;
}

bool V4l2StreamSource::requeue_held(Camera& camera) {
  const int index = camera.held;
  camera.held = -1;
  return index < 0 || requeue(camera, index);
}

bool V4l2StreamSource::drain(Camera& camera) {
  for (int n = 0; n < kMaxV4l2Buffers; ++n) {  // at most every buffer once per grab
    v4l2_buffer b{};
    b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    b.memory = V4L2_MEMORY_MMAP;
    if (device_->ioctl(camera.fd, VIDIOC_DQBUF, &b) < 0) {
      if (errno == EAGAIN)
        return true;  // nothing more finished
      note_error(camera, "VIDIOC_DQBUF", errno);
      return false;
    }
    const int index = static_cast<int>(b.index);
    if (index < 0 || index >= camera.buffer_count) {
      note_error(camera, "VIDIOC_DQBUF (buffer index out of range)", EINVAL);
      return false;
    }
    if (camera.have_sequence && b.sequence != camera.last_sequence + 1)
      stream_.driver_dropped += b.sequence - camera.last_sequence - 1;
    camera.have_sequence = true;
    camera.last_sequence = b.sequence;
    if ((b.flags & V4L2_BUF_FLAG_ERROR) != 0 || b.bytesused < camera.image_bytes) {
      ++stream_.corrupt;
      if (!requeue(camera, index))
        return false;
      continue;
    }
    if (camera.held >= 0) {
      ++stream_.superseded;
      if (!requeue_held(camera))
        return false;
    }
    camera.held = index;
    camera.held_time = exposure_time(b, stream_.dequeue_stamped);
    camera.held_sequence = b.sequence;
  }
  return true;
}

GrabResult V4l2StreamSource::grab(StereoFrame& out) {
  if (!open_)
    return {GrabStatus::kError, GrabError::kNotOpen};
  if (!out.left.matches(config_.format) || !out.right.matches(config_.format))
    return {GrabStatus::kError, GrabError::kSlotMismatch};
  Camera& left = cameras_[0];
  Camera& right = cameras_[1];
  if (!drain(left) || !drain(right)) {
    ++counters_.dropped;
    ++counters_.read_errors;
    return {GrabStatus::kError, GrabError::kRead};
  }
  if (left.held < 0 || right.held < 0)
    return {GrabStatus::kNone, GrabError::kNone};
  const rcs::Nanos apart = left.held_time - right.held_time;
  if (apart > tolerance_ || -apart > tolerance_) {
    // The older of the two cannot pair any more: the other eye's next frame is newer still.
    Camera& older = apart < 0 ? left : right;
    ++stream_.unpaired;
    if (!requeue_held(older)) {
      ++counters_.dropped;
      ++counters_.read_errors;
      return {GrabStatus::kError, GrabError::kRead};
    }
    return {GrabStatus::kNone, GrabError::kNone};
  }
  const auto* l = static_cast<const std::uint8_t*>(left.buffers[left.held].start);
  const auto* r = static_cast<const std::uint8_t*>(right.buffers[right.held].start);
  const bool converted = convert_image(l, left.stride, config_.camera_pixels, out.left) &&
                         convert_image(r, right.stride, config_.camera_pixels, out.right);
  out.timestamp = left.held_time;
  out.sequence = left.held_sequence;
  if (!requeue_held(left) || !requeue_held(right)) {
    ++counters_.dropped;
    ++counters_.read_errors;
    return {GrabStatus::kError, GrabError::kRead};
  }
  if (!converted) {
    ++counters_.dropped;
    ++counters_.decode_errors;
    return {GrabStatus::kError, GrabError::kDecode};
  }
  ++counters_.frames;
  return {GrabStatus::kFrame, GrabError::kNone};
}

}  // namespace traverse::drivers::camera
