// Binary Netpbm header parser and writer (pnm.hpp).
#include "drivers/camera/pnm.hpp"

#include <fcntl.h>
#include <limits.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>

namespace traverse::drivers::camera {
namespace {

bool is_pnm_space(std::uint8_t c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\v' || c == '\f';
}

// Skips whitespace and comments. False when the bytes run out first.
bool skip_separators(std::span<const std::uint8_t> bytes, std::size_t& i) {
  while (i < bytes.size()) {
    const std::uint8_t c = bytes[i];
    if (is_pnm_space(c)) {
      ++i;
    } else if (c == '#') {
      while (i < bytes.size() && bytes[i] != '\n' && bytes[i] != '\r')
        ++i;
    } else {
      return true;
    }
  }
  return false;
}

// A field is decimal digits ended by whitespace or a comment. Six digits are far beyond any size we
// accept, and bound the value well inside int.
PnmError read_field(std::span<const std::uint8_t> bytes, std::size_t& i, int& out) {
  if (!skip_separators(bytes, i))
    return PnmError::kTruncated;
  int value = 0;
  std::size_t digits = 0;
  while (i < bytes.size() && bytes[i] >= '0' && bytes[i] <= '9') {
    if (++digits > 6)
      return PnmError::kBadHeader;
    value = value * 10 + (bytes[i] - '0');
    ++i;
  }
  if (digits == 0)
    return PnmError::kBadHeader;
  if (i == bytes.size())
    return PnmError::kTruncated;
  if (!is_pnm_space(bytes[i]) && bytes[i] != '#')
    return PnmError::kBadHeader;  // "64x48", "255a"
  out = value;
  return PnmError::kNone;
}

bool write_all(int fd, const void* data, std::size_t size) {
  const auto* p = static_cast<const std::uint8_t*>(data);
  while (size > 0) {
    const ssize_t n = ::write(fd, p, size);
    if (n < 0) {
      if (errno == EINTR)
        continue;
      return false;
    }
    p += n;
    size -= static_cast<std::size_t>(n);
  }
  return true;
}

}  // namespace

const char* to_string(PnmError error) {
  switch (error) {
    case PnmError::kNone:
      return "none";
    case PnmError::kRead:
      return "cannot open or read the file";
    case PnmError::kBadMagic:
      return "not a binary PGM (P5) or PPM (P6) file";
    case PnmError::kBadHeader:
      return "malformed PNM header";
    case PnmError::kWrongFormat:
      return "PGM/PPM kind differs from the configured pixel format";
    case PnmError::kWrongSize:
      return "image size differs from the configured size";
    case PnmError::kWrongMaxval:
      return "maxval is not 255";
    case PnmError::kTruncated:
      return "truncated pixel data";
    case PnmError::kTrailingData:
      return "bytes after the pixel data";
  }
  return "unknown";
}

PnmError parse_pnm_header(std::span<const std::uint8_t> bytes, PnmHeader& out) {
  if (bytes.size() < 2)
    return bytes.empty() || bytes[0] == 'P' ? PnmError::kTruncated : PnmError::kBadMagic;
  if (bytes[0] != 'P' || (bytes[1] != '5' && bytes[1] != '6'))
    return PnmError::kBadMagic;
  std::size_t i = 2;
  if (i == bytes.size())
    return PnmError::kTruncated;
  if (!is_pnm_space(bytes[i]) && bytes[i] != '#')
    return PnmError::kBadHeader;  // "P65", "P6x"
  PnmHeader header;
  header.format = bytes[1] == '5' ? PixelFormat::kGrey8 : PixelFormat::kBgr8;
  for (int* field : {&header.width, &header.height, &header.maxval}) {
    if (const PnmError e = read_field(bytes, i, *field); e != PnmError::kNone)
      return e;
  }
  if (header.width < 1 || header.height < 1 || header.maxval < 1 || header.maxval > 65535)
    return PnmError::kBadHeader;
  // Exactly one whitespace character ends the header; a comment right after maxval runs to the
  // end of its line and that line end is the delimiter.
  if (bytes[i] == '#') {
    while (i < bytes.size() && bytes[i] != '\n' && bytes[i] != '\r')
      ++i;
    if (i == bytes.size())
      return PnmError::kTruncated;
  }
  header.header_bytes = i + 1;
  out = header;
  return PnmError::kNone;
}

PnmError check_pnm_header(const PnmHeader& header, const ImageFormat& want) {
  if (header.format != want.format)
    return PnmError::kWrongFormat;
  if (header.width != want.width || header.height != want.height)
    return PnmError::kWrongSize;
  if (header.maxval != 255)
    return PnmError::kWrongMaxval;
  return PnmError::kNone;
}

std::size_t format_pnm_header(const ImageFormat& format, std::span<char> out) {
  if (!format.valid() || out.empty())
    return 0;
  const int n =
      std::snprintf(out.data(), out.size(), "P%c\n%d %d\n255\n",
                    format.format == PixelFormat::kGrey8 ? '5' : '6', format.width, format.height);
  if (n < 0 || static_cast<std::size_t>(n) >= out.size())
    return 0;
  return static_cast<std::size_t>(n);
}

void swap_red_blue(std::uint8_t* pixels, std::size_t pixel_count) {
  for (std::size_t k = 0; k < pixel_count; ++k, pixels += 3) {
    const std::uint8_t b = pixels[0];
    pixels[0] = pixels[2];
    pixels[2] = b;
  }
}

PnmWriteResult write_pnm(const char* path, const Image& image) {
  const ImageFormat format{image.width, image.height, image.format};
  const int row_bytes = format.stride();
  if (path == nullptr || image.data == nullptr || !format.valid() || image.stride < row_bytes)
    return {false, EINVAL};
  char header[32];
  const std::size_t header_length = format_pnm_header(format, header);
  char temp[PATH_MAX];
  const int n = std::snprintf(temp, sizeof temp, "%s.tmp", path);
  if (header_length == 0 || n < 0 || static_cast<std::size_t>(n) >= sizeof temp)
    return {false, ENAMETOOLONG};
  const int fd = ::open(temp, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0)
    return {false, errno};
  bool ok = write_all(fd, header, header_length);
  // Converted to RGB a chunk of pixels at a time, so that no buffer is sized by the image.
  constexpr int kChunkPixels = 2048;
  std::uint8_t chunk[3 * kChunkPixels];
  for (int y = 0; ok && y < image.height; ++y) {
    const std::uint8_t* row = image.row(y);
    if (image.format == PixelFormat::kGrey8) {
      ok = write_all(fd, row, static_cast<std::size_t>(row_bytes));
      continue;
    }
    for (int x = 0; ok && x < image.width; x += kChunkPixels) {
      const int count = image.width - x < kChunkPixels ? image.width - x : kChunkPixels;
      const std::uint8_t* src = row + static_cast<std::ptrdiff_t>(3) * x;
      for (int k = 0; k < 3 * count; ++k)
        chunk[k] = src[k];
      swap_red_blue(chunk, static_cast<std::size_t>(count));
      ok = write_all(fd, chunk, static_cast<std::size_t>(3 * count));
    }
  }
  int write_errno = ok ? 0 : errno;
  if (::close(fd) != 0 && ok) {
    ok = false;
    write_errno = errno;
  }
  if (!ok) {
    ::unlink(temp);
    return {false, write_errno};
  }
  if (::rename(temp, path) != 0) {
    const int rename_errno = errno;
    ::unlink(temp);
    return {false, rename_errno};
  }
  return {true, 0};
}

}  // namespace traverse::drivers::camera
