// Fuzzes the binary PGM/PPM reader (drivers/camera/pnm and the recorded source's image read,
// drivers/camera/recorded_source; docs/camera.md) with any bytes as an image file. The header
// parser, given the first kPnmMaxHeaderBytes as the source gives it, either refuses or returns a
// header that lies inside those bytes with a size and maxval in range, and the header the writer
// makes for that size reads back the same. Read as a frame of a recorded directory configured
// for 16 x 12 colour and for 16 x 12 grey, the file gives a frame exactly when its header
// matches and it holds exactly the raster, and then the frame is the raster (red and blue
// swapped for colour); otherwise the pair is dropped and counted with a reason.
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "drivers/camera/pnm.hpp"
#include "drivers/camera/recorded_source.hpp"
#include "tests/fuzz/fuzz_support.hpp"

namespace {

namespace camera = traverse::drivers::camera;
using camera::PnmError;

constexpr int kWidth = 16;
constexpr int kHeight = 12;

// The recorded directory the image is read from: its index lists the one image as both sides.
// Removed at exit.
struct ScratchDirectory {
  std::string path;
  ~ScratchDirectory() {
    ::unlink((path + "/timestamps.txt").c_str());
    ::unlink((path + "/image.pnm").c_str());
    ::rmdir(path.c_str());
  }
};

const std::string& scratch_directory() {
  static const ScratchDirectory dir{[] {
    const char* base = ::access("/dev/shm", W_OK) == 0 ? "/dev/shm" : "/tmp";
    std::string d = std::string(base) + "/traverse_fuzz_pnm_" + std::to_string(::getpid());
    ::mkdir(d.c_str(), 0700);
    const std::string index = "0.0 image.pnm image.pnm\n";
    traverse::fuzz::ScratchFile::write_to(d + "/timestamps.txt", traverse::fuzz::as_span(index));
    return d;
  }()};
  return dir.path;
}

// What the header parser says of the file, as the recorded source reads it.
PnmError parse_as_source(std::span<const std::uint8_t> file, camera::PnmHeader& header) {
  const std::size_t window = std::min(file.size(), camera::kPnmMaxHeaderBytes);
  PnmError e = camera::parse_pnm_header(file.first(window), header);
  if (e == PnmError::kTruncated && window == camera::kPnmMaxHeaderBytes)
    e = PnmError::kBadHeader;
  if (e != PnmError::kNone)
    return e;
  TRAVERSE_FUZZ_REQUIRE(header.header_bytes >= 7 && header.header_bytes <= window);
  TRAVERSE_FUZZ_REQUIRE(header.width >= 1 && header.height >= 1);
  TRAVERSE_FUZZ_REQUIRE(header.maxval >= 1 && header.maxval <= 65535);
  TRAVERSE_FUZZ_REQUIRE(
      header.format == (file[1] == '5' ? camera::PixelFormat::kGrey8 : camera::PixelFormat::kBgr8));
  const camera::ImageFormat format{header.width, header.height, header.format};
  std::array<char, 32> text{};
  const std::size_t n = camera::format_pnm_header(format, text);
  TRAVERSE_FUZZ_REQUIRE((n > 0) == format.valid());
  if (n > 0) {
    camera::PnmHeader again;
    TRAVERSE_FUZZ_REQUIRE(
        camera::parse_pnm_header(std::span(reinterpret_cast<const std::uint8_t*>(text.data()), n),
                                 again) == PnmError::kNone);
    TRAVERSE_FUZZ_REQUIRE(again.width == header.width && again.height == header.height &&
                          again.format == header.format && again.maxval == 255 &&
                          again.header_bytes == n);
  }
  return e;
}

void read_as_frame(std::span<const std::uint8_t> file, camera::PixelFormat pixels) {
  const camera::ImageFormat format{kWidth, kHeight, pixels};
  camera::PnmHeader header;
  PnmError expected = parse_as_source(file, header);
  if (expected == PnmError::kNone)
    expected = camera::check_pnm_header(header, format);
  if (expected == PnmError::kNone) {
    const std::size_t total = header.header_bytes + format.bytes();
    expected = file.size() < total   ? PnmError::kTruncated
               : file.size() > total ? PnmError::kTrailingData
                                     : PnmError::kNone;
  }
  camera::RecordedSource source({scratch_directory(), format, false});
  camera::OpenError open_error;
  // A PNG recording is refused as a whole at open(), with the image named (docs/camera.md).
  constexpr std::uint8_t kPng[] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  const bool png = file.size() >= sizeof kPng && std::memcmp(file.data(), kPng, sizeof kPng) == 0;
  if (!source.open(open_error)) {
    TRAVERSE_FUZZ_REQUIRE(png && open_error.reason.find("is PNG") != std::string::npos);
    return;
  }
  TRAVERSE_FUZZ_REQUIRE(!png);
  std::vector<std::uint8_t> left(format.bytes(), 0xA5);
  std::vector<std::uint8_t> right(format.bytes(), 0x5A);
  camera::StereoFrame frame;
  frame.left = {left.data(), kWidth, kHeight, format.stride(), pixels};
  frame.right = {right.data(), kWidth, kHeight, format.stride(), pixels};
  const camera::GrabResult got = source.grab(frame);
  if (expected != PnmError::kNone) {
    TRAVERSE_FUZZ_REQUIRE(got.status == camera::GrabStatus::kError);
    TRAVERSE_FUZZ_REQUIRE(source.last_error() == expected && source.errors(expected) == 1);
    TRAVERSE_FUZZ_REQUIRE(source.counters().dropped == 1);
    return;
  }
  TRAVERSE_FUZZ_REQUIRE(got.status == camera::GrabStatus::kFrame);
  const std::uint8_t* raster = file.data() + header.header_bytes;
  const int channels = camera::bytes_per_pixel(pixels);
  for (std::size_t i = 0; i < format.bytes(); ++i) {
    const std::size_t channel = i % static_cast<std::size_t>(channels);
    const std::size_t from = channels == 3 ? i - channel + (2 - channel) : i;  // RGB to BGR
    TRAVERSE_FUZZ_REQUIRE(frame.left.data[i] == raster[from]);
    TRAVERSE_FUZZ_REQUIRE(frame.right.data[i] == raster[from]);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::span<const std::uint8_t> file(data, size);
  traverse::fuzz::ScratchFile::write_to(scratch_directory() + "/image.pnm", file);
  read_as_frame(file, camera::PixelFormat::kBgr8);
  read_as_frame(file, camera::PixelFormat::kGrey8);
  return 0;
}
