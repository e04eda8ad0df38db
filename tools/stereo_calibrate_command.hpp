// `traverse calibrate stereo`: the offline step that writes the stereo calibration every
// rectifier reads (paper section 3.1.1: the stereo engine "computes rectification to remove
// distortion"; DESIGN.md sections 3 and 10; docs/stereo.md "Calibrating a stereo pair"). Chessboard
// pairs in, OpenCV FileStorage YAML out: M1 D1 M2 D2 R T E F, the image size and the RMS
// reprojection errors. Follows OpenCV's samples/cpp/stereo_calib.cpp: each camera is calibrated
// on its own, then the pair with the intrinsics fixed. The file is read back through the boards'
// own reader (perception/rectify) before the command says it is done. Host only (OpenCV).
#pragma once

#include <array>
#include <iosfwd>
#include <string>
#include <utility>
#include <vector>

namespace CLI {
class App;
}

namespace traverse::tools {

struct StereoCalibrateOptions {
  std::string list;  // image list: left, right, left, right, ... (stereo_calib.xml's format)
  std::string out;   // the calibration to write (.yml or .yaml)
  int cols = 0;      // the board's inner corners
  int rows = 0;
  double square = 0.0;  // square size: sets the unit of T and so of every range
  // cornerSubPix's half window in pixels; 0 picks it per view from the corner spacing (see
  // subpixel_half_window in the .cpp). 11 is OpenCV's stereo_calib sample.
  int subpixel_half_window = 0;
};

// One camera as calibrated.
struct CameraResult {
  std::array<double, 9> matrix{};
  std::array<double, 5> distortion{};  // k1 k2 p1 p2 k3
  double rms_px = 0.0;
};

struct StereoCalibrationResult {
  int width = 0;
  int height = 0;
  int pairs_used = 0;
  std::vector<std::pair<std::string, std::string>> skipped;  // pairs without the board in both
  std::array<CameraResult, 2> camera;
  std::array<double, 9> rotation{};
  std::array<double, 3> translation{};
  double rms_stereo_px = 0.0;
};

// The calibration itself, from image files. False with `error` naming the file (or the list) on
// failure; fewer than three usable pairs is a failure.
bool calibrate_stereo(const std::vector<std::pair<std::string, std::string>>& pairs, int cols,
                      int rows, double square, int subpixel_half_window,
                      StereoCalibrationResult& result, std::string& error);

// Reads an image list (any FileStorage format: its first top-level node is a sequence of file
// names, relative to the list's folder) into pairs.
bool read_image_list(const std::string& list_path,
                     std::vector<std::pair<std::string, std::string>>& pairs, std::string& error);

// Exit codes: 0 written, 1 bad input (a message on err naming the file or option).
int run_stereo_calibrate_command(const StereoCalibrateOptions& options, std::ostream& out,
                                 std::ostream& err);

// Registers `calibrate stereo` on `app` (the `traverse` program); returns the subcommand, which
// is set when the user ran it.
CLI::App* add_stereo_calibrate_command(CLI::App& app, StereoCalibrateOptions& options);

}  // namespace traverse::tools
