// Binary Netpbm images (PGM "P5" for grey, PPM "P6" for colour, maxval 255): the recorded-frame
// format (DESIGN.md section 5, "recorded (a log or directory)"; section 3, no allocation after
// start-up; format in docs/camera.md). Our own small header parser and writer, so that reading a
// recording needs no OpenCV, allocates nothing, and builds and runs on every board.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include "drivers/camera/frame.hpp"

namespace traverse::drivers::camera {

// Why a file is not a usable frame. Each reason is counted on its own by the recorded source.
enum class PnmError : std::uint8_t {
  kNone,
  kRead,          // cannot open or read the file
  kBadMagic,      // not "P5" or "P6" (PNG, ASCII P2/P3, garbage)
  kBadHeader,     // malformed or over-long header (missing field, not a number, no delimiter)
  kWrongFormat,   // P5 where colour is configured or P6 where grey is
  kWrongSize,     // width or height differ from the configured size
  kWrongMaxval,   // maxval other than 255 (16-bit or scaled samples)
  kTruncated,     // fewer pixel bytes than the header promises
  kTrailingData,  // bytes after the raster (one image a file)
};
constexpr std::size_t kPnmErrorCount = 9;
const char* to_string(PnmError error);

// A header longer than this is refused (kBadHeader): comments are for a line of provenance.
constexpr std::size_t kPnmMaxHeaderBytes = 4096;

struct PnmHeader {
  PixelFormat format = PixelFormat::kBgr8;  // P5: kGrey8, P6: kBgr8 (the file itself is RGB)
  int width = 0;
  int height = 0;
  int maxval = 0;
  std::size_t header_bytes = 0;  // offset of the first pixel byte
};

// Parses a header per the Netpbm spec: magic, then width, height and maxval separated by
// whitespace (space, tab, CR, LF, VT, FF) and '#' comments running to the end of a line, then
// exactly one whitespace character before the raster. `bytes` is the start of the file (it may
// hold raster bytes after the header too). Reports kBadMagic, kBadHeader or kNone; the size and
// maxval are returned for the caller to check. Allocation-free.
PnmError parse_pnm_header(std::span<const std::uint8_t> bytes, PnmHeader& out);

// Checks a parsed header against what the source is configured to deliver.
PnmError check_pnm_header(const PnmHeader& header, const ImageFormat& want);

// "P6\n<w> <h>\n255\n" (P5 for grey) with a terminating NUL; returns its length, 0 when `out` is
// too small or the format invalid. 32 bytes is always enough.
std::size_t format_pnm_header(const ImageFormat& format, std::span<char> out);

// PPM stores RGB; frames are BGR (OpenCV order). Swaps bytes 0 and 2 of each pixel in place.
void swap_red_blue(std::uint8_t* pixels, std::size_t pixel_count);

struct PnmWriteResult {
  bool ok = false;
  int errno_value = 0;
};

// Writes `image` as P5 (grey) or P6 (BGR converted to RGB) to `path`, through "<path>.tmp" and
// rename(), so a reader never sees half a file. For the simulator and recorders; allocation-free
// (fixed buffers, POSIX calls), so a recorder may call it every frame.
PnmWriteResult write_pnm(const char* path, const Image& image);

}  // namespace traverse::drivers::camera
