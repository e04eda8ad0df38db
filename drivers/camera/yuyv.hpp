// Pixel conversions from what V4L2 cameras send to what SP1 takes (ImageFormat's grey or BGR
// rows), in our own integer code so every board converts the same bytes to the same pixels and
// no board needs OpenCV (issue 26 item 3). YUYV is 4:2:2, two pixels in four bytes Y0 U Y1 V,
// limited range (Y 16..235) as UVC cameras send it; BGR comes from ITU-R BT.601 in 8.8 fixed point.
// Allocation-free.
#pragma once

#include <cstdint>

#include "drivers/camera/frame.hpp"

namespace traverse::drivers::camera {

// One row each: `width` pixels (even for YUYV) from `src` into `dst`.
void yuyv_row_to_bgr(const std::uint8_t* src, int width, std::uint8_t* dst);
void yuyv_row_to_grey(const std::uint8_t* src, int width, std::uint8_t* dst);
void grey_row_to_bgr(const std::uint8_t* src, int width, std::uint8_t* dst);

// The camera's pixel layouts this code reads.
enum class CameraPixels : std::uint8_t { kYuyv, kGrey };
const char* to_string(CameraPixels pixels);
constexpr int camera_bytes_per_pixel(CameraPixels pixels) {
  return pixels == CameraPixels::kYuyv ? 2 : 1;
}

// A whole image of `src_stride` bytes per row into `dst` (its size and format are the target's).
// False when the conversion does not exist (odd width for YUYV) or sizes disagree.
bool convert_image(const std::uint8_t* src, int src_stride, CameraPixels pixels, Image& dst);

}  // namespace traverse::drivers::camera
