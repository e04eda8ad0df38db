// The V4L2 system calls the streaming camera source makes (open, close, ioctl, mmap, munmap),
// behind a small interface so that its tests run against an in-process model of the kernel's
// queue (tests/drivers/camera/fake_v4l2.hpp): the build machines have no /dev/video and cannot
// load the vivid driver. The kernel's implementation forwards to the system calls. Each call
// returns what the system call returns and sets errno the same way (-1 or MAP_FAILED on failure).
// OpenCV-free; builds on every board (DESIGN.md section 5, "Cameras").
#pragma once

#include <sys/types.h>

#include <cstddef>

namespace traverse::drivers::camera {

class V4l2Device {
 public:
  virtual ~V4l2Device() = default;
  virtual int open(const char* path, int flags) = 0;
  virtual int close(int fd) = 0;
  // Retries EINTR itself, so a caller sees EINTR never.
  virtual int ioctl(int fd, unsigned long request, void* argument) = 0;
  virtual void* mmap(std::size_t length, int protection, int flags, int fd, off_t offset) = 0;
  virtual int munmap(void* address, std::size_t length) = 0;
};

// The kernel's V4L2: the system calls themselves.
V4l2Device& kernel_v4l2();

}  // namespace traverse::drivers::camera
