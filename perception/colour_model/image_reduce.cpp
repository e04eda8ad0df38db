#include "perception/colour_model/image_reduce.hpp"

namespace traverse::perception {

bool reduce_image(const BgrView& image, ReducedImage& out) {
  if (image.data == nullptr || image.width < kReducedWidth || image.height < kReducedHeight ||
      image.stride < 3 * image.width) {
    return false;
  }
  for (int rv = 0; rv < kReducedHeight; ++rv) {
    const int v0 = reduced_block_start(rv, image.height, kReducedHeight);
    const int v1 = reduced_block_start(rv + 1, image.height, kReducedHeight);
    for (int ru = 0; ru < kReducedWidth; ++ru) {
      const int u0 = reduced_block_start(ru, image.width, kReducedWidth);
      const int u1 = reduced_block_start(ru + 1, image.width, kReducedWidth);
      std::uint32_t sum[3] = {0, 0, 0};
      for (int v = v0; v < v1; ++v) {
        const std::uint8_t* p = image.pixel(u0, v);
        for (int u = u0; u < u1; ++u, p += 3) {
          sum[0] += p[0];
          sum[1] += p[1];
          sum[2] += p[2];
        }
      }
      const auto n = static_cast<std::uint32_t>((u1 - u0) * (v1 - v0));
      std::uint8_t* o = &out.bgr[3 * (rv * kReducedWidth + ru)];
      for (int c = 0; c < 3; ++c)
        o[c] = static_cast<std::uint8_t>((sum[c] + n / 2) / n);
    }
  }
  return true;
}

}  // namespace traverse::perception
