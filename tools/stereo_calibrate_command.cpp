#include "tools/stereo_calibrate_command.hpp"

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ostream>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/core/utils/logger.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "firmware_like/rcs/config_file.hpp"
#include "perception/rectify/stereo_calibration.hpp"
#include "perception/rectify/stereo_rectification.hpp"
#include "tools/image_file.hpp"

namespace traverse::tools {
namespace {

// Chessboard photographs above this side are refused before decoding (issue 29 item 4).
constexpr int kMaxCalibrationImageSide = 8192;
// An image list names a few dozen files; anything this large is not one.
constexpr std::size_t kMaxImageListBytes = 1u << 20;

std::string fixed(double v, int digits) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.*f", digits, v);
  return buffer;
}

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() &&
         s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// cornerSubPix's half window: OpenCV's sample uses 11 (a 23x23 window), right for its 640x480
// views of a near board, but a window wider than a square reaches the neighbouring corners and
// pulls the estimate by pixels (a far board on a 512x384 camera has 13-pixel squares). So: at most
// 11, and less than half the smallest spacing between neighbouring corners found. On OpenCV's own
// 13 sample pairs this lowers the RMS errors from 0.41/0.46/0.45 px to 0.24/0.35/0.32 px
// (tests/fixtures/stereo/README.md).
int automatic_half_window(const std::vector<cv::Point2f>& corners, cv::Size board) {
  double spacing = 1e9;
  for (int y = 0; y < board.height; ++y) {
    for (int x = 0; x < board.width; ++x) {
      const cv::Point2f& p = corners[static_cast<std::size_t>(y * board.width + x)];
      if (x + 1 < board.width)
        spacing = std::min(
            spacing, cv::norm(p - corners[static_cast<std::size_t>(y * board.width + x + 1)]));
      if (y + 1 < board.height)
        spacing = std::min(
            spacing, cv::norm(p - corners[static_cast<std::size_t>((y + 1) * board.width + x)]));
    }
  }
  return std::clamp(static_cast<int>(spacing / 2.0) - 1, 2, 11);
}

}  // namespace

bool read_image_list(const std::string& list_path,
                     std::vector<std::pair<std::string, std::string>>& pairs, std::string& error) {
  std::vector<std::string> names;
  // FileStorage opens the file itself and would wait on a FIFO or read /dev/zero forever.
  rcs::ConfigError file_error;
  if (!rcs::check_regular_file(list_path, kMaxImageListBytes, "an image list", file_error)) {
    error = list_path + ": cannot open the image list (" + file_error.reason + ")";
    return false;
  }
  try {
    cv::FileStorage list(list_path, cv::FileStorage::READ);
    if (!list.isOpened()) {
      error = list_path + ": cannot open the image list";
      return false;
    }
    const cv::FileNode node = list.getFirstTopLevelNode();
    if (!node.isSeq()) {
      error = list_path + ": not an image list (its first entry must be a sequence of file names)";
      return false;
    }
    for (const cv::FileNode& n : node) {
      if (!n.isString()) {
        error = list_path + ": entry " + std::to_string(names.size() + 1) + " is not a file name";
        return false;
      }
      names.push_back(static_cast<std::string>(n));
    }
  } catch (const cv::Exception& e) {
    error = list_path + ": not an image list (" + e.err + ")";
    return false;
  }
  if (names.size() % 2 != 0) {
    error = list_path + ": " + std::to_string(names.size()) +
            " images; the list must alternate left and right";
    return false;
  }
  const std::size_t slash = list_path.find_last_of('/');
  const std::string folder = slash == std::string::npos ? "" : list_path.substr(0, slash + 1);
  pairs.clear();
  for (std::size_t i = 0; i + 1 < names.size(); i += 2) {
    auto full = [&](const std::string& name) {
      return !name.empty() && name.front() == '/' ? name : folder + name;
    };
    pairs.emplace_back(full(names[i]), full(names[i + 1]));
  }
  return true;
}

bool calibrate_stereo(const std::vector<std::pair<std::string, std::string>>& pairs, int cols,
                      int rows, double square, int subpixel_half_window,
                      StereoCalibrationResult& result, std::string& error) {
  cv::setNumThreads(0);
  result = StereoCalibrationResult{};
  const cv::Size board(cols, rows);
  if (cols < 2 || rows < 2 || !(square > 0.0) || !std::isfinite(square)) {
    error = "the board needs at least 2x2 inner corners and a square size > 0";
    return false;
  }
  std::vector<cv::Point3f> board_points;
  for (int y = 0; y < rows; ++y)
    for (int x = 0; x < cols; ++x)
      board_points.emplace_back(static_cast<float>(x * square), static_cast<float>(y * square),
                                0.0F);
  std::vector<std::vector<cv::Point3f>> object;
  std::vector<std::vector<cv::Point2f>> corners[2];
  cv::Size size;
  for (const auto& [left, right] : pairs) {
    std::vector<cv::Point2f> found[2];
    bool ok = true;
    const std::string* paths[2] = {&left, &right};
    for (int k = 0; k < 2; ++k) {
      const std::string& path = *paths[k];
      cv::Mat image;
      if (!load_image(path, cv::IMREAD_GRAYSCALE, kMaxCalibrationImageSide, image, error))
        return false;
      if (size.area() == 0)
        size = image.size();
      if (image.size() != size) {
        error = path + ": " + std::to_string(image.cols) + "x" + std::to_string(image.rows) +
                " differs from the first image's " + std::to_string(size.width) + "x" +
                std::to_string(size.height);
        return false;
      }
      if (!ok)
        continue;  // both images are still read, so a bad file is named whatever the board
      ok = cv::findChessboardCorners(image, board, found[k],
                                     cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE);
      if (ok) {
        const int half = subpixel_half_window > 0 ? subpixel_half_window
                                                  : automatic_half_window(found[k], board);
        cv::cornerSubPix(
            image, found[k], cv::Size(half, half), cv::Size(-1, -1),
            cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 30, 0.01));
      }
    }
    if (!ok) {
      result.skipped.emplace_back(left, right);
      continue;
    }
    object.push_back(board_points);
    corners[0].push_back(found[0]);
    corners[1].push_back(found[1]);
  }
  if (object.size() < 3) {
    error = "only " + std::to_string(object.size()) + " of " + std::to_string(pairs.size()) +
            " pairs show the " + std::to_string(cols) + "x" + std::to_string(rows) +
            " board in both images; at least three are needed";
    return false;
  }
  cv::Mat m[2], d[2];
  std::vector<cv::Mat> rvecs, tvecs;
  for (int k = 0; k < 2; ++k) {
    result.camera[static_cast<std::size_t>(k)].rms_px =
        cv::calibrateCamera(object, corners[k], size, m[k], d[k], rvecs, tvecs);
  }
  cv::Mat r, t, e, f;
  result.rms_stereo_px = cv::stereoCalibrate(object, corners[0], corners[1], m[0], d[0], m[1], d[1],
                                             size, r, t, e, f, cv::CALIB_FIX_INTRINSIC);
  result.width = size.width;
  result.height = size.height;
  result.pairs_used = static_cast<int>(object.size());
  for (int k = 0; k < 2; ++k) {
    CameraResult& c = result.camera[static_cast<std::size_t>(k)];
    for (int i = 0; i < 9; ++i)
      c.matrix[static_cast<std::size_t>(i)] = m[k].at<double>(i / 3, i % 3);
    for (int i = 0; i < 5; ++i)
      c.distortion[static_cast<std::size_t>(i)] = d[k].at<double>(0, i);
  }
  for (int i = 0; i < 9; ++i)
    result.rotation[static_cast<std::size_t>(i)] = r.at<double>(i / 3, i % 3);
  for (int i = 0; i < 3; ++i)
    result.translation[static_cast<std::size_t>(i)] = t.at<double>(i, 0);
  return true;
}

namespace {

bool write_calibration(const std::string& path, const StereoCalibrationResult& c, double square,
                       std::string& error) {
  auto matrix = [](const double* values, int rows, int cols) {
    return cv::Mat(rows, cols, CV_64F, const_cast<double*>(values)).clone();
  };
  const cv::Mat r = matrix(c.rotation.data(), 3, 3), t = matrix(c.translation.data(), 3, 1);
  // E = [t]x R and F = M2^-T E M1^-1, as stereoCalibrate returns them, for tools that want them.
  const cv::Mat tx =
      (cv::Mat_<double>(3, 3) << 0, -c.translation[2], c.translation[1], c.translation[2], 0,
       -c.translation[0], -c.translation[1], c.translation[0], 0);
  const cv::Mat e = tx * r;
  const cv::Mat m1 = matrix(c.camera[0].matrix.data(), 3, 3),
                m2 = matrix(c.camera[1].matrix.data(), 3, 3);
  cv::Mat f = m2.inv().t() * e * m1.inv();
  f /= f.at<double>(2, 2);
  try {
    cv::FileStorage fs(path, cv::FileStorage::WRITE);
    if (!fs.isOpened()) {
      error = path + ": cannot write";
      return false;
    }
    fs << "image_width" << c.width << "image_height" << c.height;
    fs << "M1" << m1 << "D1" << matrix(c.camera[0].distortion.data(), 1, 5);
    fs << "M2" << m2 << "D2" << matrix(c.camera[1].distortion.data(), 1, 5);
    fs << "R" << r << "T" << t << "E" << e << "F" << f;
    fs << "pairs" << c.pairs_used << "square_size" << square;
    fs << "rms_left" << c.camera[0].rms_px << "rms_right" << c.camera[1].rms_px << "rms_stereo"
       << c.rms_stereo_px;
    fs.release();
  } catch (const cv::Exception& ex) {
    error = path + ": cannot write (" + ex.err + ")";
    return false;
  }
  return true;
}

void print_camera(std::ostream& out, const char* name, const CameraResult& c) {
  out << name << " camera: rms " << fixed(c.rms_px, 3) << " px, fx " << fixed(c.matrix[0], 2)
      << " fy " << fixed(c.matrix[4], 2) << " cx " << fixed(c.matrix[2], 2) << " cy "
      << fixed(c.matrix[5], 2) << ", k1 " << fixed(c.distortion[0], 4) << " k2 "
      << fixed(c.distortion[1], 4) << " p1 " << fixed(c.distortion[2], 5) << " p2 "
      << fixed(c.distortion[3], 5) << " k3 " << fixed(c.distortion[4], 4) << "\n";
}

}  // namespace

int run_stereo_calibrate_command(const StereoCalibrateOptions& options, std::ostream& out,
                                 std::ostream& err) {
  auto fail = [&](const std::string& what) {
    err << "error: " << what << "\n";
    return 1;
  };
  // Our errors name the file; OpenCV's own log lines about the same failure would only repeat it.
  cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
  // FileStorage picks the format from the name; the boards read YAML and XML, not JSON.
  if (!ends_with(options.out, ".yml") && !ends_with(options.out, ".yaml") &&
      !ends_with(options.out, ".xml"))
    return fail(options.out +
                ": the calibration is written as YAML (.yml, .yaml) or XML (.xml), "
                "the forms the boards' rectifier reads");
  std::vector<std::pair<std::string, std::string>> pairs;
  std::string error;
  if (!read_image_list(options.list, pairs, error))
    return fail(error);
  StereoCalibrationResult result;
  if (!calibrate_stereo(pairs, options.cols, options.rows, options.square,
                        options.subpixel_half_window, result, error))
    return fail(options.list + ": " + error);
  for (const auto& [left, right] : result.skipped)
    out << "skipped pair " << left << " " << right << " (board not found in both)\n";
  out << result.pairs_used << " of " << pairs.size() << " pairs used, " << result.width << "x"
      << result.height << " images\n";
  print_camera(out, "left", result.camera[0]);
  print_camera(out, "right", result.camera[1]);
  const std::array<double, 3>& t = result.translation;
  const double baseline = std::sqrt(t[0] * t[0] + t[1] * t[1] + t[2] * t[2]);
  const std::array<double, 3> om = perception::rectify::vector_from_rotation(result.rotation);
  const double angle_deg =
      std::sqrt(om[0] * om[0] + om[1] * om[1] + om[2] * om[2]) * 180.0 / 3.14159265358979323846;
  out << "stereo: rms " << fixed(result.rms_stereo_px, 3) << " px, baseline " << fixed(baseline, 4)
      << " (unit of --square), T " << fixed(t[0], 4) << " " << fixed(t[1], 4) << " "
      << fixed(t[2], 4) << ", R turns " << fixed(angle_deg, 3) << " deg\n";
  if (!write_calibration(options.out, result, options.square, error))
    return fail(error);
  // Read back as a board reads it: the file must be one the vehicle accepts.
  perception::rectify::StereoCalibration calibration;
  perception::rectify::CalibrationError read_error;
  if (!perception::rectify::load_stereo_calibration(options.out, calibration, read_error))
    return fail("the written calibration is refused by the boards' reader: " +
                read_error.to_string());
  const perception::CameraModel camera =
      perception::rectify::rectified_camera(perception::rectify::stereo_rectify(calibration, 0.0));
  out << "rectified left camera: f " << fixed(camera.focal_px, 2) << " px, cx "
      << fixed(camera.cx, 2) << " cy " << fixed(camera.cy, 2) << ", baseline "
      << fixed(camera.baseline_m, 4) << "\n";
  out << "wrote " << options.out << "\n";
  return 0;
}

CLI::App* add_stereo_calibrate_command(CLI::App& app, StereoCalibrateOptions& options) {
  CLI::App* calibrate = app.add_subcommand("calibrate", "Calibration tools");
  calibrate->require_subcommand(1);
  CLI::App* stereo = calibrate->add_subcommand(
      "stereo",
      "Stereo calibration from chessboard pairs (OpenCV's method: each camera, then the pair) to "
      "the OpenCV YAML file the rectifiers read (docs/stereo.md). Prints each camera's "
      "intrinsics and RMS error, the pair's RMS error and baseline, and the rectified camera.");
  stereo
      ->add_option("--list", options.list,
                   "Image list (OpenCV stereo_calib.xml format: left, right, left, right, ... "
                   "relative to the list's folder)")
      ->required();
  stereo->add_option("--board-cols", options.cols, "Inner corners along the board's rows")
      ->required()
      ->check(CLI::Range(2, 100));
  stereo->add_option("--board-rows", options.rows, "Inner corners along the board's columns")
      ->required()
      ->check(CLI::Range(2, 100));
  stereo
      ->add_option("--square", options.square,
                   "Square size; its unit (metres for the vehicle) is the unit of T and of "
                   "every range")
      ->required()
      ->check(CLI::PositiveNumber);
  stereo->add_option("--out", options.out, "Calibration to write (.yml, or .xml)")->required();
  stereo
      ->add_option("--subpixel-window", options.subpixel_half_window,
                   "Corner refinement half window in pixels (11: OpenCV's sample); default: from "
                   "the corner spacing of each view")
      ->check(CLI::Range(2, 30));
  return stereo;
}

}  // namespace traverse::tools
