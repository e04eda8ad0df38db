#include "tools/image_file.hpp"

#include <cstdint>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "firmware_like/rcs/config_file.hpp"

namespace traverse::tools {

namespace {

std::uint32_t be16(std::string_view b, std::size_t at) {
  return (static_cast<std::uint8_t>(b[at]) << 8) | static_cast<std::uint8_t>(b[at + 1]);
}
std::uint32_t be32(std::string_view b, std::size_t at) {
  return (be16(b, at) << 16) | be16(b, at + 2);
}
std::int32_t le32(std::string_view b, std::size_t at) {
  std::uint32_t v = 0;
  for (int i = 3; i >= 0; --i)
    v = (v << 8) | static_cast<std::uint8_t>(b[at + static_cast<std::size_t>(i)]);
  return static_cast<std::int32_t>(v);
}

bool png_size(std::string_view b, ImageSize& size, std::string& error) {
  // Signature (8), then the IHDR chunk: length (4), "IHDR", width and height big-endian.
  if (b.size() < 24 || b.substr(12, 4) != "IHDR") {
    error = "a PNG without its IHDR header";
    return false;
  }
  const std::uint32_t w = be32(b, 16), h = be32(b, 20);
  if (w == 0 || h == 0 || w > 0x7FFFFFFFu || h > 0x7FFFFFFFu) {
    error = "a PNG declaring " + std::to_string(w) + "x" + std::to_string(h) + " pixels";
    return false;
  }
  size = {static_cast<int>(w), static_cast<int>(h)};
  return true;
}

bool jpeg_size(std::string_view b, ImageSize& size, std::string& error) {
  // Segments after SOI: 0xFF, a marker, a big-endian length counting itself; the frame header
  // (SOF0..SOF15 but DHT 0xC4, JPG 0xC8 and DAC 0xCC) holds precision, height, width.
  std::size_t at = 2;
  while (at + 4 <= b.size()) {
    if (static_cast<std::uint8_t>(b[at]) != 0xFF) {
      error = "a damaged JPEG (no marker at byte " + std::to_string(at) + ")";
      return false;
    }
    const std::uint8_t marker = static_cast<std::uint8_t>(b[at + 1]);
    if (marker == 0xFF) {  // fill byte
      ++at;
      continue;
    }
    if (marker == 0xD8 || marker == 0x01 || (marker >= 0xD0 && marker <= 0xD7)) {
      at += 2;  // markers without a length
      continue;
    }
    const std::uint32_t length = be16(b, at + 2);
    const bool frame =
        marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 && marker != 0xCC;
    if (frame) {
      if (at + 9 > b.size() || length < 7) {
        error = "a JPEG whose frame header is cut short";
        return false;
      }
      const int h = static_cast<int>(be16(b, at + 5)), w = static_cast<int>(be16(b, at + 7));
      if (w == 0 || h == 0) {
        error = "a JPEG declaring " + std::to_string(w) + "x" + std::to_string(h) + " pixels";
        return false;
      }
      size = {w, h};
      return true;
    }
    if (marker == 0xD9 || marker == 0xDA || length < 2) {
      break;  // end of image or start of scan before any frame header
    }
    at += 2 + length;
  }
  error = "a JPEG without a frame header";
  return false;
}

bool pnm_size(std::string_view b, ImageSize& size, std::string& error) {
  // "P1".."P6", then width and height as decimal text, with whitespace and '#' comments between.
  std::size_t at = 2;
  long values[2] = {0, 0};
  for (long& v : values) {
    for (;;) {
      while (at < b.size() && (b[at] == ' ' || b[at] == '\t' || b[at] == '\r' || b[at] == '\n'))
        ++at;
      if (at < b.size() && b[at] == '#') {
        while (at < b.size() && b[at] != '\n')
          ++at;
        continue;
      }
      break;
    }
    std::size_t digits = 0;
    while (at < b.size() && b[at] >= '0' && b[at] <= '9' && digits < 10) {
      v = v * 10 + (b[at] - '0');
      ++at;
      ++digits;
    }
    if (digits == 0 || digits == 10 || v == 0) {
      error = "a PNM header without a valid width and height";
      return false;
    }
  }
  if (values[0] > 0x7FFFFFFF || values[1] > 0x7FFFFFFF) {
    error = "a PNM declaring " + std::to_string(values[0]) + "x" + std::to_string(values[1]);
    return false;
  }
  size = {static_cast<int>(values[0]), static_cast<int>(values[1])};
  return true;
}

bool bmp_size(std::string_view b, ImageSize& size, std::string& error) {
  // BITMAPFILEHEADER (14 bytes), then BITMAPINFOHEADER: width and height as signed little-endian
  // at 18 and 22 (a negative height is a top-down bitmap).
  if (b.size() < 26) {
    error = "a BMP header cut short";
    return false;
  }
  const std::int64_t w = le32(b, 18), h = le32(b, 22);
  const std::int64_t ah = h < 0 ? -h : h;
  if (w <= 0 || ah == 0 || ah > 0x7FFFFFFF) {
    error = "a BMP declaring " + std::to_string(w) + "x" + std::to_string(h) + " pixels";
    return false;
  }
  size = {static_cast<int>(w), static_cast<int>(ah)};
  return true;
}

}  // namespace

bool read_image_size(std::string_view b, ImageSize& size, std::string& error) {
  if (b.size() >= 8 && b.substr(0, 8) == std::string_view("\x89PNG\r\n\x1a\n", 8))
    return png_size(b, size, error);
  if (b.size() >= 3 && static_cast<std::uint8_t>(b[0]) == 0xFF &&
      static_cast<std::uint8_t>(b[1]) == 0xD8)
    return jpeg_size(b, size, error);
  if (b.size() >= 3 && b[0] == 'P' && b[1] >= '1' && b[1] <= '6')
    return pnm_size(b, size, error);
  if (b.size() >= 2 && b[0] == 'B' && b[1] == 'M')
    return bmp_size(b, size, error);
  error = "not a PNG, JPEG, PNM or BMP image";
  return false;
}

bool load_image(const std::string& path, int imread_flags, int max_side, cv::Mat& out,
                std::string& error) {
  std::string bytes;
  rcs::ConfigError read_error;
  if (!rcs::read_small_file(path, kMaxImageFileBytes, "an image", bytes, read_error)) {
    error = path + ": cannot read the image (" + read_error.reason + ")";
    return false;
  }
  ImageSize size;
  std::string why;
  if (!read_image_size(bytes, size, why)) {
    error = path + ": cannot read the image (" + why + ")";
    return false;
  }
  if (size.width > max_side || size.height > max_side) {
    error = path + ": " + std::to_string(size.width) + "x" + std::to_string(size.height) +
            " is larger than " + std::to_string(max_side) + "x" + std::to_string(max_side) +
            " (refused before decoding)";
    return false;
  }
  try {
    const std::vector<unsigned char> buffer(bytes.begin(), bytes.end());
    out = cv::imdecode(buffer, imread_flags);
  } catch (const cv::Exception& e) {
    error = path + ": cannot read the image (OpenCV: " + e.msg + ")";
    return false;
  }
  if (out.empty()) {
    error = path + ": cannot read the image (damaged or truncated)";
    return false;
  }
  return true;
}

}  // namespace traverse::tools
