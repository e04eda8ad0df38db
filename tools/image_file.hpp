// Reading an image file for the host tools (plan --grid, stereo, classify, calibrate stereo) with
// the checks cv::imread lacks (issue 29 item 4): the file is opened without blocking and must be a
// regular file of bounded size (a FIFO or /dev/zero cannot hang a tool), its width and height are
// read from the header and refused above the tool's limit before any pixel is decoded (a 3.5 MB
// PNG declaring 60000 x 60000 pixels, or a 20000 x 20000 one, is never expanded), and OpenCV's
// exceptions become an error naming the file instead of an abort.
#pragma once

#include <string>
#include <string_view>

#include <opencv2/core.hpp>

namespace traverse::tools {

// Files above this are refused unread.
constexpr std::size_t kMaxImageFileBytes = 256u << 20;

struct ImageSize {
  int width = 0;
  int height = 0;
};

// The width and height a PNG, JPEG, PNM (P1..P6) or BMP header declares; false with `error` for
// another format or a header too short or damaged to say.
bool read_image_size(std::string_view bytes, ImageSize& size, std::string& error);

// Decodes `path` with `imread_flags` (cv::IMREAD_GRAYSCALE, cv::IMREAD_COLOR). Refuses, with
// "PATH: cannot read the image (why)" or "PATH: WxH is larger than ..." in `error`: what is not a
// regular file of at most kMaxImageFileBytes, an image whose declared width or height is above
// `max_side`, and one OpenCV cannot decode.
bool load_image(const std::string& path, int imread_flags, int max_side, cv::Mat& out,
                std::string& error);

}  // namespace traverse::tools
