// Fuzzes the stereo calibration parser (perception/rectify/stereo_calibration; docs/stereo.md),
// both of cv::FileStorage's forms, YAML and XML. Any text is either refused with a reason and a
// line inside the text, or accepted as a calibration an engineer could have measured: an image
// size in 1..kMaxImageSide, finite numbers only, camera matrices with fx, fy > 0 and a last row
// 0 0 1, 4/5/8/12/14 distortion coefficients, a rotation (R R^T = I, det R > 0) and a baseline
// that is not zero. Written back as YAML and as XML, it reads back equal.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>
#include <string_view>

#include "perception/rectify/stereo_calibration.hpp"
#include "tests/fuzz/fuzz_support.hpp"

namespace {

namespace rectify = traverse::perception::rectify;
const std::string kSource = "fuzz_calibration.yml";

std::string numbers(const double* v, std::size_t n, const char* separator) {
  std::string out;
  for (std::size_t i = 0; i < n; ++i) {
    char text[40];
    std::snprintf(text, sizeof text, "%.17g", v[i]);
    out += (i > 0 ? separator : "") + std::string(text);
  }
  return out;
}

struct Matrix {
  const char* key;
  int rows, cols;
  const double* data;
};

std::string as_yaml(const rectify::StereoCalibration& c, const Matrix (&m)[6]) {
  std::string text = "%YAML:1.0\n---\nimage_width: " + std::to_string(c.width) +
                     "\nimage_height: " + std::to_string(c.height) + "\n";
  for (const Matrix& x : m) {
    text += std::string(x.key) + ": !!opencv-matrix\n   rows: " + std::to_string(x.rows) +
            "\n   cols: " + std::to_string(x.cols) + "\n   dt: d\n   data: [ " +
            numbers(x.data, static_cast<std::size_t>(x.rows * x.cols), ", ") + " ]\n";
  }
  return text;
}

std::string as_xml(const rectify::StereoCalibration& c, const Matrix (&m)[6]) {
  std::string text = "<?xml version=\"1.0\"?>\n<opencv_storage>\n<image_width>" +
                     std::to_string(c.width) + "</image_width>\n<image_height>" +
                     std::to_string(c.height) + "</image_height>\n";
  for (const Matrix& x : m) {
    text += "<" + std::string(x.key) + " type_id=\"opencv-matrix\">\n  <rows>" +
            std::to_string(x.rows) + "</rows>\n  <cols>" + std::to_string(x.cols) +
            "</cols>\n  <dt>d</dt>\n  <data>\n    " +
            numbers(x.data, static_cast<std::size_t>(x.rows * x.cols), " ") + "</data></" + x.key +
            ">\n";
  }
  return text + "</opencv_storage>\n";
}

bool same(const rectify::StereoCalibration& a, const rectify::StereoCalibration& b) {
  for (int k = 0; k < 2; ++k) {
    if (a.camera[k].matrix != b.camera[k].matrix ||
        a.camera[k].distortion != b.camera[k].distortion ||
        a.camera[k].distortion_count != b.camera[k].distortion_count)
      return false;
  }
  return a.width == b.width && a.height == b.height && a.rotation == b.rotation &&
         a.translation == b.translation;
}

template <std::size_t N>
bool all_finite(const std::array<double, N>& v) {
  return std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
}

void check_accepted(const rectify::StereoCalibration& c) {
  TRAVERSE_FUZZ_REQUIRE(c.width >= 1 && c.width <= rectify::kMaxImageSide);
  TRAVERSE_FUZZ_REQUIRE(c.height >= 1 && c.height <= rectify::kMaxImageSide);
  for (const rectify::CameraIntrinsics& cam : c.camera) {
    TRAVERSE_FUZZ_REQUIRE(all_finite(cam.matrix) && all_finite(cam.distortion));
    TRAVERSE_FUZZ_REQUIRE(cam.matrix[0] > 0.0 && cam.matrix[4] > 0.0);
    TRAVERSE_FUZZ_REQUIRE(cam.matrix[3] == 0.0 && cam.matrix[6] == 0.0 && cam.matrix[7] == 0.0 &&
                          cam.matrix[8] == 1.0);
    const int n = cam.distortion_count;
    TRAVERSE_FUZZ_REQUIRE(n == 4 || n == 5 || n == 8 || n == 12 || n == 14);
  }
  TRAVERSE_FUZZ_REQUIRE(all_finite(c.rotation) && all_finite(c.translation));
  const auto& r = c.rotation;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      const double dot =
          r[3 * i] * r[3 * j] + r[3 * i + 1] * r[3 * j + 1] + r[3 * i + 2] * r[3 * j + 2];
      TRAVERSE_FUZZ_REQUIRE(std::fabs(dot - (i == j ? 1.0 : 0.0)) <= 1e-6);
    }
  }
  const double det = r[0] * (r[4] * r[8] - r[5] * r[7]) - r[1] * (r[3] * r[8] - r[5] * r[6]) +
                     r[2] * (r[3] * r[7] - r[4] * r[6]);
  TRAVERSE_FUZZ_REQUIRE(det > 0.0);
  TRAVERSE_FUZZ_REQUIRE(std::hypot(c.translation[0], c.translation[1], c.translation[2]) > 0.0);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  rectify::StereoCalibration c;
  rectify::CalibrationError error;
  if (!rectify::parse_stereo_calibration(text, kSource, c, error)) {
    TRAVERSE_FUZZ_REQUIRE(!error.reason.empty() && error.file == kSource);
    const int lines = 1 + static_cast<int>(std::count(text.begin(), text.end(), '\n'));
    TRAVERSE_FUZZ_REQUIRE(error.line >= 1 && error.line <= lines);
    return 0;
  }
  check_accepted(c);
  const Matrix matrices[6] = {
      {"M1", 3, 3, c.camera[0].matrix.data()},
      {"D1", 1, c.camera[0].distortion_count, c.camera[0].distortion.data()},
      {"M2", 3, 3, c.camera[1].matrix.data()},
      {"D2", 1, c.camera[1].distortion_count, c.camera[1].distortion.data()},
      {"R", 3, 3, c.rotation.data()},
      {"T", 3, 1, c.translation.data()},
  };
  for (const std::string& again : {as_yaml(c, matrices), as_xml(c, matrices)}) {
    rectify::StereoCalibration reread;
    if (!rectify::parse_stereo_calibration(again, "again", reread, error)) {
      std::fprintf(stderr, "%s\n%s\n", again.c_str(), error.to_string().c_str());
      TRAVERSE_FUZZ_REQUIRE(!"an accepted calibration reads back");
    }
    TRAVERSE_FUZZ_REQUIRE(same(reread, c));
  }
  return 0;
}
