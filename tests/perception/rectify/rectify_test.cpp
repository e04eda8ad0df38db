// The board rectifier without OpenCV (perception/rectify; paper section 3.1.1; docs/stereo.md
// "Rectification on the boards"), on every build including aarch64 and armhf: the calibration
// parser reads the fixture file and refuses damaged ones with file:line, synthetic calibrations
// give known answers (identity and shift maps without distortion, a known point with barrel
// distortion), and MapRectifyStage remaps without allocating.
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

#include "perception/rectify/map_rectify_stage.hpp"
#include "tests/support/alloc_guard.hpp"
#include "tests/support/temp_dir.hpp"

namespace traverse::perception {
namespace {

using rectify::CalibrationError;
using rectify::StereoCalibration;

const std::string kFixtures = std::string(TRAVERSE_SOURCE_DIR) + "/tests/fixtures/stereo/";

std::string matrix(const std::string& name, int rows, int cols, const std::string& data) {
  return name + ": !!opencv-matrix\n   rows: " + std::to_string(rows) +
         "\n   cols: " + std::to_string(cols) + "\n   dt: d\n   data: [ " + data + " ]\n";
}

// A calibration file as FileStorage writes it: two pinhole cameras, the right one `baseline`
// along the left one's +x (T = -baseline), with the given distortion and principal points.
std::string calibration_text(int width, int height, double f, double cx1, double cx2, double cy,
                             const std::string& distortion = "0., 0., 0., 0., 0.",
                             double baseline = 0.12) {
  auto camera = [&](double cx) {
    return std::to_string(f) + ", 0., " + std::to_string(cx) + ", 0., " + std::to_string(f) + ", " +
           std::to_string(cy) + ", 0., 0., 1.";
  };
  return "%YAML:1.0\n---\nimage_width: " + std::to_string(width) +
         "\nimage_height: " + std::to_string(height) + "\n" + matrix("M1", 3, 3, camera(cx1)) +
         matrix("D1", 1, 5, distortion) + matrix("M2", 3, 3, camera(cx2)) +
         matrix("D2", 1, 5, distortion) + matrix("R", 3, 3, "1., 0., 0., 0., 1., 0., 0., 0., 1.") +
         matrix("T", 3, 1, std::to_string(-baseline) + ", 0., 0.") + "eye: left\n";
}

StereoCalibration parse_or_fail(const std::string& text) {
  StereoCalibration c;
  CalibrationError error;
  EXPECT_TRUE(rectify::parse_stereo_calibration(text, "synthetic.yml", c, error))
      << error.to_string();
  return c;
}

// The raw pixel a map entry samples.
void sampled(const rectify::RectifyMap& map, int u, int v, double& x, double& y) {
  const std::size_t i = static_cast<std::size_t>(v) * map.width + u;
  x = map.xy[2 * i] + (map.fraction[i] & 31) / 32.0;
  y = map.xy[2 * i + 1] + (map.fraction[i] >> 5) / 32.0;
}

TEST(StereoCalibrationFile, FixtureReads) {
  StereoCalibration c;
  CalibrationError error;
  ASSERT_TRUE(rectify::load_stereo_calibration(kFixtures + "stereo_calibration.yml", c, error))
      << error.to_string();
  EXPECT_EQ(c.width, 640);
  EXPECT_EQ(c.height, 480);
  // Values as written in the file.
  EXPECT_DOUBLE_EQ(c.camera[0].matrix[0], 5.3606450600977178e+02);
  EXPECT_DOUBLE_EQ(c.camera[1].matrix[5], 2.4695310241153831e+02);
  EXPECT_EQ(c.camera[0].distortion_count, 5);
  EXPECT_DOUBLE_EQ(c.camera[0].distortion[4], 2.5213894415323473e-01);
  EXPECT_DOUBLE_EQ(c.camera[1].distortion[0], -2.8059253361629571e-01);
  EXPECT_DOUBLE_EQ(c.rotation[1], 4.1282199459514004e-03);
  EXPECT_DOUBLE_EQ(c.translation[0], -3.3442039258836780e+00);
  EXPECT_DOUBLE_EQ(c.translation[2], 5.2817085666235143e-02);
}

TEST(StereoCalibrationFile, RotationVectorBecomesMatrix) {
  // A rotation of 0.1 rad about y, given as a vector, and back.
  const std::array<double, 9> m = rectify::rotation_from_vector({0.0, 0.1, 0.0});
  EXPECT_NEAR(m[0], std::cos(0.1), 1e-15);
  EXPECT_NEAR(m[2], std::sin(0.1), 1e-15);
  EXPECT_NEAR(m[6], -std::sin(0.1), 1e-15);
  EXPECT_NEAR(m[4], 1.0, 1e-15);
  const std::array<double, 3> r = rectify::vector_from_rotation(m);
  EXPECT_NEAR(r[0], 0.0, 1e-15);
  EXPECT_NEAR(r[1], 0.1, 1e-15);
  EXPECT_NEAR(r[2], 0.0, 1e-15);
  std::string text = calibration_text(64, 48, 50.0, 31.5, 31.5, 23.5);
  const std::size_t at = text.find("R: !!opencv-matrix");
  const std::size_t end = text.find("T: !!opencv-matrix");
  text.replace(at, end - at, matrix("R", 3, 1, "0., 1.0000000000000001e-01, 0."));
  const StereoCalibration c = parse_or_fail(text);
  for (int i = 0; i < 9; ++i)
    EXPECT_NEAR(c.rotation[static_cast<std::size_t>(i)], m[static_cast<std::size_t>(i)], 1e-15);
}

// Found by fuzz_stereo_calibration's rules: a rotation vector whose length overflows (each element
// finite) became a matrix of NaN, which passed the R R^T = I check (every comparison with NaN is
// false), so the calibration was accepted with a NaN rotation.
TEST(StereoCalibrationFile, RotationVectorTooLongForADoubleIsRefused) {
  std::string text = calibration_text(64, 48, 50.0, 31.5, 31.5, 23.5);
  const std::size_t at = text.find("R: !!opencv-matrix");
  const std::size_t end = text.find("T: !!opencv-matrix");
  text.replace(at, end - at, matrix("R", 3, 1, "1e200, 1e200, 1e200"));
  StereoCalibration c;
  CalibrationError error;
  ASSERT_FALSE(rectify::parse_stereo_calibration(text, "big_r.yml", c, error));
  EXPECT_NE(error.reason.find("is not a rotation"), std::string::npos) << error.to_string();
  EXPECT_EQ(c.width, 0);  // untouched
}

// Each damaged file is refused with the line of the mistake and a reason naming it.
TEST(StereoCalibrationFile, DamagedFilesAreRefusedWithFileAndLine) {
  const std::string good = calibration_text(64, 48, 50.0, 31.5, 31.5, 23.5);
  auto replaced = [&](const std::string& from, const std::string& to) {
    std::string s = good;
    const std::size_t at = s.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    s.replace(at, from.size(), to);
    return s;
  };
  // Lines of the good text: 3 image_width, 4 image_height, 5 M1 (data on 9), 10 D1, 15 M2,
  // 20 D2, 25 R, 30 T (data on 34), 35 eye.
  struct Case {
    std::string text;
    std::string expected;  // "line: reason fragment"
  };
  const Case cases[] = {
      {replaced("image_width: 64\n", ""), ":34: missing key 'image_width'"},
      {replaced("image_width: 64", "image_width: 0"), ":3: image_width must be an integer"},
      {replaced("image_height: 48", "image_height: 100000"), ":4: image_height must be an integer"},
      {replaced("image_width: 64", "image_width: sixty"), ":3: image_width must be an integer"},
      {replaced("0., 0., 0., 0., 0. ]\nM2", ".nan, 0., 0., 0., 0. ]\nM2"),
       ":14: \".nan\" is not a number"},
      {replaced("-0.120000, 0., 0.", "-1e999, 0., 0."), ":34: \"-1e999\" is not a number"},
      {replaced("-0.120000, 0., 0.", "-0.12, 0., 0., 4."),
       ":30: matrix T is 3x1 but has 4 numbers"},
      {replaced("M1: !!opencv-matrix\n   rows: 3", "M1: !!opencv-matrix\n   rows: 2"),
       ":5: matrix M1 is 2x3 but has 9 numbers"},
      {replaced("rows: 3\n   cols: 3\n   dt: d\n   data: [ 1., 0.",
                "rows: 3\n   cols: 1\n   dt: d\n   data: [ 1., 0."),
       ":25: matrix R is 3x1 but has 9"},
      {replaced(
           "D1: !!opencv-matrix\n   rows: 1\n   cols: 5\n   dt: d\n   data: [ 0., 0., 0., 0., 0. ]",
           "D1: !!opencv-matrix\n   rows: 1\n   cols: 3\n   dt: d\n   data: [ 0., 0., 0. ]"),
       ":10: matrix D1 must be a vector of 4, 5, 8, 12 or 14"},
      {replaced("rows: 1\n   cols: 5", "rows: 1000\n   cols: 5"),
       ":11: rows must be an integer 1..16"},
      {replaced("T: !!opencv-matrix", "T2: !!opencv-matrix"), ":35: missing key 'T'"},
      {replaced("-0.120000, 0., 0.", "0., 0., 0."), ":30: matrix T is zero"},
      {replaced("1., 0., 0., 0., 1., 0., 0., 0., 1.", "1., 0., 0., 0., 2., 0., 0., 0., 1."),
       ":25: matrix R is not a rotation"},
      {replaced("eye: left\n", "eye: left\nR: 3\n"), ":36: key 'R' given twice (first on line 25)"},
      {replaced("   dt: d\n   data: [ 0., 0., 0., 0., 0. ]\nM2",
                "   dt: d\n   data: [ 0., 0., 0., 0., 0.\nM2"),
       ":15: data list not closed"},
      {replaced("   dt: d\n", "   dt: 3d\n"), ":8: dt must be a single-channel numeric type"},
      {replaced("%YAML:1.0\n", ""), ":1: not an OpenCV YAML calibration"},
      {replaced("eye: left\n", "just some words\n"), ":35: expected \"key: value\""},
      {replaced("0., 0., 1. ]\nD1", "0., 0., 2. ]\nD1"), ":5: matrix M1 is no camera matrix"},
      {replaced("M1: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n",
                "M1: !!opencv-matrix\n   rows: 3\n   cols: 3\n"),
       ":5: matrix M1 lacks dt"},
      {replaced("image_height: 48", "image_height: !!opencv-matrix"),
       ":4: matrix image_height lacks rows"},
  };
  for (const Case& c : cases) {
    StereoCalibration out;
    out.width = 7;
    CalibrationError error;
    EXPECT_FALSE(rectify::parse_stereo_calibration(c.text, "bad.yml", out, error)) << c.expected;
    EXPECT_NE(("bad.yml:" + std::to_string(error.line) + ": " + error.reason).find(c.expected),
              std::string::npos)
        << "got \"" << error.to_string() << "\", expected \"" << c.expected << "\"";
    EXPECT_EQ(error.to_string().rfind("bad.yml:", 0), 0u);
    EXPECT_EQ(out.width, 7) << "a refused file leaves the output untouched";
  }
}

TEST(StereoCalibrationFile, XmlImageListAndNonFilesAreRefused) {
  StereoCalibration c;
  CalibrationError error;
  // OpenCV's image list (XML) is not a calibration.
  EXPECT_FALSE(rectify::load_stereo_calibration(kFixtures + "stereo_calib.xml", c, error));
  EXPECT_NE(error.to_string().find("stereo_calib.xml:31: missing key 'image_width'"),
            std::string::npos)
      << error.to_string();
  test::TempDir dir;
  const std::string folder = dir.path().string();
  EXPECT_FALSE(rectify::load_stereo_calibration(folder, c, error));
  EXPECT_NE(error.to_string().find(folder + ":0: not a regular file (a directory)"),
            std::string::npos)
      << error.to_string();
  // A FIFO with no writer: refused at once instead of hanging start-up.
  const std::string fifo = folder + "/calib.fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_FALSE(rectify::load_stereo_calibration(fifo, c, error));
  EXPECT_NE(error.to_string().find(":0: not a regular file (a FIFO)"), std::string::npos)
      << error.to_string();
  const std::string missing = folder + "/missing.yml";
  EXPECT_FALSE(rectify::load_stereo_calibration(missing, c, error));
  EXPECT_NE(error.to_string().find(missing + ":0: cannot open file"), std::string::npos);
  const std::string big = folder + "/big.yml";
  {
    std::ofstream f(big);
    f << calibration_text(64, 48, 50.0, 31.5, 31.5, 23.5);
    f << std::string(rectify::kMaxCalibrationFileBytes, '#');
  }
  EXPECT_FALSE(rectify::load_stereo_calibration(big, c, error));
  EXPECT_NE(error.to_string().find("byte limit for a calibration file"), std::string::npos)
      << error.to_string();
}

// FileStorage's XML form of a calibration, as it writes it: the same values as the YAML form.
TEST(StereoCalibrationFile, XmlFormReads) {
  const std::string xml = R"(<?xml version="1.0"?>
<opencv_storage>
<image_width>64</image_width>
<image_height>48</image_height>
<M1 type_id="opencv-matrix">
  <rows>3</rows>
  <cols>3</cols>
  <dt>d</dt>
  <data>
    50. 0. 31.5 0. 50. 23.5 0. 0. 1.</data></M1>
<D1 type_id="opencv-matrix">
  <rows>1</rows>
  <cols>5</cols>
  <dt>d</dt>
  <data>
    -0.2 0. 0. 0. 0.</data></D1>
<M2 type_id="opencv-matrix">
  <rows>3</rows>
  <cols>3</cols>
  <dt>d</dt>
  <data>
    50. 0. 31.5 0. 50.
    23.5 0. 0. 1.</data></M2>
<D2 type_id="opencv-matrix">
  <rows>1</rows>
  <cols>5</cols>
  <dt>d</dt>
  <data>
    -0.2 0. 0. 0. 0.</data></D2>
<R type_id="opencv-matrix">
  <rows>3</rows>
  <cols>3</cols>
  <dt>d</dt>
  <data>
    1. 0. 0. 0. 1. 0. 0. 0. 1.</data></R>
<T type_id="opencv-matrix">
  <rows>3</rows>
  <cols>1</cols>
  <dt>d</dt>
  <data>
    -0.12 0. 0.</data></T>
<eye>left</eye>
</opencv_storage>
)";
  const StereoCalibration x = parse_or_fail(xml);
  const StereoCalibration y =
      parse_or_fail(calibration_text(64, 48, 50.0, 31.5, 31.5, 23.5, "-0.2, 0., 0., 0., 0."));
  EXPECT_EQ(x.width, y.width);
  EXPECT_EQ(x.height, y.height);
  for (std::size_t k = 0; k < 2; ++k) {
    EXPECT_EQ(x.camera[k].matrix, y.camera[k].matrix);
    EXPECT_EQ(x.camera[k].distortion, y.camera[k].distortion);
    EXPECT_EQ(x.camera[k].distortion_count, 5);
  }
  EXPECT_EQ(x.rotation, y.rotation);
  EXPECT_EQ(x.translation, y.translation);

  // Damaged: the line of the mistake again (a matrix's shape error is at its key's line, a
  // missing close at the last line with text).
  struct Case {
    std::string from, to, expected;
  };
  const Case cases[] = {
      {"23.5 0. 0. 1.</data></M2>", "23.5 0. nan 1.</data></M2>", ":23: \"nan\" is not finite"},
      {"<rows>1</rows>\n  <cols>5</cols>", "<rows>1</rows>\n  <cols>4</cols>",
       ":11: matrix D1 is 1x4 but has 5 numbers"},
      {"-0.12 0. 0.</data></T>", "-0.12 0. 0.</data>", ":36: element <T> not closed by </T>"},
      {"<eye>left</eye>", "<R>again</R>", ":42: key 'R' given twice (first on line 30)"},
      {"</opencv_storage>", "", ":42: no closing </opencv_storage>"},
      {"<opencv_storage>", "<storage>", ":1: an XML file without <opencv_storage>"},
  };
  for (const Case& c : cases) {
    std::string text = xml;
    const std::size_t at = text.find(c.from);
    ASSERT_NE(at, std::string::npos) << c.from;
    text.replace(at, c.from.size(), c.to);
    StereoCalibration out;
    CalibrationError error;
    EXPECT_FALSE(rectify::parse_stereo_calibration(text, "bad.xml", out, error)) << c.expected;
    EXPECT_NE(error.to_string().find("bad.xml" + c.expected), std::string::npos)
        << "got \"" << error.to_string() << "\", expected \"" << c.expected << "\"";
  }
}

// No distortion, the same cameras, R = I, principal point at the centre: nothing to do, so the
// rectified cameras are the raw ones and both maps are the identity.
TEST(MapRectify, PinholePairGivesIdentityMaps) {
  const StereoCalibration c = parse_or_fail(calibration_text(64, 48, 50.0, 31.5, 31.5, 23.5));
  MapRectifyStage stage;
  stage.build(c, 0.0);
  const CameraModel camera = stage.camera();
  EXPECT_NEAR(camera.focal_px, 50.0, 1e-9);
  EXPECT_NEAR(camera.cx, 31.5, 1e-9);
  EXPECT_NEAR(camera.cy, 23.5, 1e-9);
  EXPECT_NEAR(camera.baseline_m, 0.12, 1e-12);
  for (int side = 0; side < 2; ++side) {
    for (int i = 0; i < 9; ++i)
      EXPECT_NEAR(stage.rectification().rotation[side][i], i % 4 == 0 ? 1.0 : 0.0, 1e-15);
    const rectify::RectifyMap& map = stage.map(side);
    for (int v = 0; v < 48; ++v)
      for (int u = 0; u < 64; ++u) {
        double x = 0, y = 0;
        sampled(map, u, v, x, y);
        ASSERT_EQ(x, u) << u << "," << v;
        ASSERT_EQ(y, v) << u << "," << v;
      }
  }
  // The rectified images are the grabbed ones: SP1 may colour points from the grabbed image.
  EXPECT_TRUE(stage.keeps_geometry());
  // Disparity d maps to depth f B / d through Q: Q(3,2) = 1/B, Q(2,3) = f.
  EXPECT_NEAR(stage.rectification().q[11], 50.0, 1e-9);
  EXPECT_NEAR(stage.rectification().q[14], 1.0 / 0.12, 1e-9);
}

// Principal points 4 px apart: CALIB_ZERO_DISPARITY puts both at the mean, so with alpha -1 (no
// zoom) the left map is a shift by -2 px and the right one by +2 px. With alpha 0 the zoom is
// the one that keeps both shifted images filling the frame: s = c / (c - 2) at the left edge.
TEST(MapRectify, PrincipalPointsApartGiveShiftMaps) {
  const StereoCalibration c = parse_or_fail(calibration_text(64, 48, 50.0, 29.5, 33.5, 23.5));
  MapRectifyStage stage;
  stage.build(c, -1.0);
  EXPECT_FALSE(stage.keeps_geometry());
  EXPECT_NEAR(stage.camera().cx, 31.5, 1e-9);
  EXPECT_NEAR(stage.camera().focal_px, 50.0, 1e-9);
  for (int side = 0; side < 2; ++side) {
    const double shift = side == 0 ? -2.0 : 2.0;
    for (int v = 0; v < 48; ++v)
      for (int u = 0; u < 64; ++u) {
        double x = 0, y = 0;
        sampled(stage.map(side), u, v, x, y);
        ASSERT_EQ(x, u + shift) << side << ": " << u << "," << v;
        ASSERT_EQ(y, v);
      }
  }
  stage.build(c, 0.0);
  // OpenCV's zoom for alpha 0: the largest of cx / (cx - inner.x) and (w - cx) / (inner right
  // edge - cx) over both cameras; the grid spans 0..w, shifted by -+2 px into the new camera.
  const double cx = 31.5;
  const double s = std::max(cx / (cx - 2.0), (64.0 - cx) / (64.0 - 2.0 - cx));
  EXPECT_NEAR(stage.camera().focal_px, 50.0 * s, 1e-4);
}

// Barrel distortion k1 = -0.2: a scene point at normalised (xn, yn) is seen raw at
// f xn (1 + k1 r^2) + c (the distortion model), and in the rectified image (alpha -1: the focal
// length OpenCV picks is the mean, f) at f xn + c. The map must send the second to the first.
TEST(MapRectify, KnownDistortionSendsAKnownPoint) {
  const double f = 100.0, cx = 63.5, cy = 47.5, k1 = -0.2;
  const StereoCalibration c =
      parse_or_fail(calibration_text(128, 96, f, cx, cx, cy, "-0.2, 0., 0., 0., 0."));
  MapRectifyStage stage;
  stage.build(c, -1.0);
  ASSERT_NEAR(stage.camera().focal_px, f, 1e-9);
  ASSERT_NEAR(stage.camera().cx, cx, 1e-6);  // the corners are symmetric about the centre
  ASSERT_NEAR(stage.camera().cy, cy, 1e-6);
  for (const auto& [u, v] : {std::pair{100, 80}, std::pair{10, 20}, std::pair{64, 10}}) {
    const double xn = (u - cx) / f, yn = (v - cy) / f;
    const double r2 = xn * xn + yn * yn;
    const double raw_x = f * xn * (1 + k1 * r2) + cx;
    const double raw_y = f * yn * (1 + k1 * r2) + cy;
    for (int side = 0; side < 2; ++side) {
      double x = 0, y = 0;
      sampled(stage.map(side), u, v, x, y);
      // The table holds 1/32-pixel steps: within half a step of the true raw point.
      EXPECT_NEAR(x, raw_x, 1.0 / 64 + 1e-9) << u << "," << v;
      EXPECT_NEAR(y, raw_y, 1.0 / 64 + 1e-9) << u << "," << v;
    }
    // And cv::undistortPoints' inverse takes the raw point back (5 iterations: 0.01 px).
    double ux = 0, uy = 0;
    rectify::undistort_point(c.camera[0], raw_x, raw_y, ux, uy);
    EXPECT_NEAR(ux * f + cx, u, 0.01);
    EXPECT_NEAR(uy * f + cy, v, 0.01);
  }
}

// A ramp through the identity maps comes out unchanged; a shift map moves it by whole pixels,
// with the pixels shifted in from outside the raw image black; frames of another size are
// refused; and the remap allocates nothing.
TEST(MapRectify, RemapsAndAllocatesNothing) {
  MapRectifyStage stage;
  GreyView none;
  EXPECT_FALSE(stage.rectify(none, none));  // not built yet
  stage.build(parse_or_fail(calibration_text(64, 48, 50.0, 29.5, 33.5, 23.5)), -1.0);
  std::vector<std::uint8_t> left(64 * 48), right(64 * 48);
  for (int v = 0; v < 48; ++v)
    for (int u = 0; u < 64; ++u) {
      left[static_cast<std::size_t>(v * 64 + u)] = static_cast<std::uint8_t>(3 * u + v);
      right[static_cast<std::size_t>(v * 64 + u)] = static_cast<std::uint8_t>(200 - 2 * u);
    }
  const GreyView l{left.data(), 64, 48, 64}, r{right.data(), 64, 48, 64};
  ASSERT_TRUE(stage.rectify(l, r));
  for (int v = 0; v < 48; ++v)
    for (int u = 0; u < 64; ++u) {
      const int expected_left = u - 2 >= 0 ? 3 * (u - 2) + v : 0;
      // The right map samples u + 2: past the last column, the bilinear pair reaches outside.
      const int expected_right = u + 2 < 64 ? 200 - 2 * (u + 2) : 0;
      ASSERT_EQ(stage.left().row(v)[u], expected_left) << u << "," << v;
      ASSERT_EQ(stage.right().row(v)[u], expected_right) << u << "," << v;
    }
  EXPECT_FALSE(stage.rectify(GreyView{left.data(), 63, 48, 64}, r));
  EXPECT_FALSE(stage.rectify(l, GreyView{right.data(), 64, 47, 64}));
  EXPECT_FALSE(stage.rectify(GreyView{nullptr, 64, 48, 64}, r));

  ASSERT_TRUE(test::allocation_counting_active());
  const std::uint8_t* out = stage.left().data;
  bool ok = true;
  const std::uint64_t n =
      test::allocations_in_steady_state(2, 20, [&] { ok = stage.rectify(l, r) && ok; });
  EXPECT_TRUE(ok);
  EXPECT_EQ(n, 0u);
  EXPECT_EQ(stage.left().data, out);  // the same preallocated image every time
}

TEST(MapRectify, OpenRefusesDamagedFileAndStaysUnusable) {
  test::TempDir dir;
  const std::string path = (dir.path() / "bad.yml").string();
  {
    std::ofstream f(path);
    f << "%YAML:1.0\n---\nimage_width: 64\n";
  }
  MapRectifyStage stage;
  CalibrationError error;
  EXPECT_FALSE(stage.open(path, error));
  EXPECT_EQ(error.to_string(), path + ":3: missing key 'image_height'");
  EXPECT_FALSE(stage.ready());
  CameraModel camera;
  EXPECT_FALSE(load_rectified_camera(path, camera, error));
  // The fixture opens, and the camera it gives matches what load_rectified_camera reads.
  ASSERT_TRUE(stage.open(kFixtures + "stereo_calibration.yml", error)) << error.to_string();
  ASSERT_TRUE(load_rectified_camera(kFixtures + "stereo_calibration.yml", camera, error));
  EXPECT_EQ(camera.focal_px, stage.camera().focal_px);
  EXPECT_EQ(camera.cx, stage.camera().cx);
  EXPECT_EQ(camera.baseline_m, stage.camera().baseline_m);
  // The sample cameras: rectified f about 520 px, 3.34 board squares apart.
  EXPECT_NEAR(camera.focal_px, 520.47, 0.01);
  EXPECT_NEAR(camera.baseline_m, 3.3449, 0.001);
}

}  // namespace
}  // namespace traverse::perception
