// The reduced image of SP1's colour classifier (paper section 3.1.2: "The original image is
// resized down to 128 x 96 through an averaging filter"): each output pixel is the rounded mean of
// its block of the full BGR8 image. Blocks are exact when the full size is a multiple of 128 x 96
// (640 x 480 gives 5 x 5 blocks); otherwise block edges are floor(i * width / 128). OpenCV-free.
#pragma once

#include <array>
#include <cstdint>

namespace traverse::perception {

constexpr int kReducedWidth = 128;
constexpr int kReducedHeight = 96;
constexpr int kReducedPixels = kReducedWidth * kReducedHeight;

// A packed BGR8 view of any buffer: the layout of drivers/camera/frame.hpp's Image.
struct BgrView {
  const std::uint8_t* data = nullptr;
  int width = 0;
  int height = 0;
  int stride = 0;  // bytes per row, >= 3 * width

  const std::uint8_t* pixel(int u, int v) const {
    return data + static_cast<long>(v) * stride + 3 * u;
  }
};

struct ReducedImage {
  std::array<std::uint8_t, 3 * kReducedPixels> bgr{};  // packed, row-major

  const std::uint8_t* pixel(int u, int v) const { return &bgr[3 * (v * kReducedWidth + u)]; }
};

// First full-image column (or row) of reduced column (row) i.
constexpr int reduced_block_start(int i, int full, int reduced) {
  return static_cast<int>(static_cast<long>(i) * full / reduced);
}

// False (out untouched) when the image is smaller than 128 x 96 or has no data.
bool reduce_image(const BgrView& image, ReducedImage& out);

}  // namespace traverse::perception
