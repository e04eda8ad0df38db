// The kernel's V4L2 calls (v4l2_device.hpp).
#include "drivers/camera/v4l2_device.hpp"

#include <fcntl.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cerrno>

namespace traverse::drivers::camera {
namespace {

class KernelV4l2 final : public V4l2Device {
 public:
  int open(const char* path, int flags) override { return ::open(path, flags); }
  int close(int fd) override { return ::close(fd); }
  int ioctl(int fd, unsigned long request, void* argument) override {
    int result = 0;
    do {
      result = ::ioctl(fd, request, argument);
    } while (result < 0 && errno == EINTR);
    return result;
  }
  void* mmap(std::size_t length, int protection, int flags, int fd, off_t offset) override {
    return ::mmap(nullptr, length, protection, flags, fd, offset);
  }
  int munmap(void* address, std::size_t length) override { return ::munmap(address, length); }
};

}  // namespace

V4l2Device& kernel_v4l2() {
  static KernelV4l2 kernel;
  return kernel;
}

}  // namespace traverse::drivers::camera
