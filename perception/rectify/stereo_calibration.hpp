// The OpenCV stereo calibration file read without OpenCV, so the boards can rectify real cameras
// (paper section 3.1.1: the stereo engine "computes rectification to remove distortion";
// DESIGN.md section 3; docs/stereo.md "Rectification on the boards"). The file is the YAML that
// cv::FileStorage writes (tools' `traverse stereo calibrate`, sim/camera/calibration_writer):
// image_width, image_height and M1 D1 M2 D2 R T as `!!opencv-matrix` entries; other keys (E, F,
// the RMS errors, ...) are skipped. FileStorage's XML form (<opencv_storage>, a matrix as
// <M1 type_id="opencv-matrix"><rows>...) is read too. Our own small parser, start-up only (it
// allocates); every mistake comes back as "file:line: reason".
#pragma once

#include <array>
#include <cstddef>
#include <string>
#include <string_view>

namespace traverse::perception::rectify {

// A calibration is a few hundred bytes of text; anything larger is not one.
constexpr std::size_t kMaxCalibrationFileBytes = 256u << 10;
// Image sides above this are refused as absurd (StereoRectifier's limit too).
constexpr int kMaxImageSide = 8192;
// OpenCV's distortion vector: k1 k2 p1 p2 [k3 [k4 k5 k6 [s1 s2 s3 s4 [tau_x tau_y]]]].
constexpr std::size_t kMaxDistortion = 14;

// One camera: its matrix (row-major, fx 0 cx / 0 fy cy / 0 0 1) and distortion, zero-padded to
// 14 coefficients; `distortion_count` is how many the file gave (4, 5, 8, 12 or 14).
struct CameraIntrinsics {
  std::array<double, 9> matrix{};
  std::array<double, kMaxDistortion> distortion{};
  int distortion_count = 0;
};

struct StereoCalibration {
  int width = 0;
  int height = 0;
  std::array<CameraIntrinsics, 2> camera;  // [0] left (M1 D1), [1] right (M2 D2)
  // The right camera from the left: X_right = R X_left + T. A rotation vector in the file
  // (3 elements, OpenCV accepts either) is turned into the matrix here.
  std::array<double, 9> rotation{};
  std::array<double, 3> translation{};
};

struct CalibrationError {
  std::string file;
  int line = 0;  // 0 when the file could not be read at all
  std::string reason;
  std::string to_string() const { return file + ":" + std::to_string(line) + ": " + reason; }
};

// Reads the file (non-blocking open; not a regular file, or over kMaxCalibrationFileBytes, is
// refused before it is read, as rcs::ConfigDocument does). On failure `out` is untouched.
bool load_stereo_calibration(const std::string& path, StereoCalibration& out,
                             CalibrationError& error);
bool parse_stereo_calibration(std::string_view text, const std::string& source_name,
                              StereoCalibration& out, CalibrationError& error);

// OpenCV's Rodrigues formulas (cv::Rodrigues), both ways: a rotation vector (axis times angle in
// radians) to a row-major matrix, and a matrix (orthonormalised first, as OpenCV does by SVD) to
// the vector.
std::array<double, 9> rotation_from_vector(const std::array<double, 3>& r);
std::array<double, 3> vector_from_rotation(const std::array<double, 9>& m);

}  // namespace traverse::perception::rectify
