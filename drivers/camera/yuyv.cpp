// YUYV and grey camera rows to SP1's pixels (yuyv.hpp).
#include "drivers/camera/yuyv.hpp"

#include <cstring>

namespace traverse::drivers::camera {
namespace {

std::uint8_t clamp_byte(int v) {
  return static_cast<std::uint8_t>(v < 0 ? 0 : (v > 255 ? 255 : v));
}

// BT.601 limited range: R = 1.164 (Y - 16) + 1.596 (V - 128), G = 1.164 (Y - 16) - 0.391 (U - 128)
// - 0.813 (V - 128), B = 1.164 (Y - 16) + 2.018 (U - 128), in units of 1/256.
void put_bgr(int y, int u, int v, std::uint8_t* out) {
  const int c = 298 * (y - 16) + 128;
  out[0] = clamp_byte((c + 516 * u) >> 8);
  out[1] = clamp_byte((c - 100 * u - 208 * v) >> 8);
  out[2] = clamp_byte((c + 409 * v) >> 8);
}

}  // namespace

const char* to_string(CameraPixels pixels) {
  return pixels == CameraPixels::kYuyv ? "YUYV" : "GREY";
}

void yuyv_row_to_bgr(const std::uint8_t* src, int width, std::uint8_t* dst) {
  for (int x = 0; x + 1 < width; x += 2, src += 4, dst += 6) {
    const int u = src[1] - 128, v = src[3] - 128;
    put_bgr(src[0], u, v, dst);
    put_bgr(src[2], u, v, dst + 3);
  }
}

void yuyv_row_to_grey(const std::uint8_t* src, int width, std::uint8_t* dst) {
  for (int x = 0; x < width; ++x)
    dst[x] = src[2 * x];
}

void grey_row_to_bgr(const std::uint8_t* src, int width, std::uint8_t* dst) {
  for (int x = 0; x < width; ++x, dst += 3)
    dst[0] = dst[1] = dst[2] = src[x];
}

bool convert_image(const std::uint8_t* src, int src_stride, CameraPixels pixels, Image& dst) {
  if (src == nullptr || dst.data == nullptr || dst.width <= 0 || dst.height <= 0)
    return false;
  if (src_stride < dst.width * camera_bytes_per_pixel(pixels))
    return false;
  if (pixels == CameraPixels::kYuyv && dst.width % 2 != 0)
    return false;
  for (int y = 0; y < dst.height; ++y) {
    const std::uint8_t* s = src + static_cast<std::ptrdiff_t>(y) * src_stride;
    std::uint8_t* d = dst.row(y);
    if (pixels == CameraPixels::kYuyv) {
      if (dst.format == PixelFormat::kBgr8)
        yuyv_row_to_bgr(s, dst.width, d);
      else
        yuyv_row_to_grey(s, dst.width, d);
    } else if (dst.format == PixelFormat::kBgr8) {
      grey_row_to_bgr(s, dst.width, d);
    } else {
      std::memcpy(d, s, static_cast<std::size_t>(dst.width));
    }
  }
  return true;
}

}  // namespace traverse::drivers::camera
