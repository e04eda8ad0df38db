// A planar chessboard as the simulated stereo rig sees it, for calibrating with known truth
// (DESIGN.md sections 8 and 10; docs/stereo.md "Calibrating a stereo pair"): each camera of an
// eye renders the board at a known pose through the rig's true pinhole intrinsics and its radial
// distortion (CameraRig::unproject), 4x4 supersampled so corners land where they should to a
// small fraction of a pixel. `traverse calibrate stereo` run on these views must give back the
// rig's focal length, principal point and baseline. Host only, start-up/test code (allocates).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "sim/camera/camera_rig.hpp"

namespace traverse::sim {

struct Chessboard {
  int cols = 9;  // inner corners along a row (OpenCV's pattern width)
  int rows = 6;  // inner corners along a column
  double square_m = 0.06;
};

// The board in the left camera's optical frame (x right, y down, z forward, metres): its first
// inner corner at `origin`, its rows along `x_axis` and its columns along `y_axis` (unit vectors).
struct BoardPose {
  std::array<double, 3> origin{};
  std::array<double, 3> x_axis{1, 0, 0};
  std::array<double, 3> y_axis{0, 1, 0};
};

// The board centred on (x_m, y_m, distance_m), turned by `roll` about the optical axis, then
// tilted by `tilt_x` about the camera's x axis and `tilt_y` about its y axis (radians).
BoardPose board_pose_facing(const Chessboard& board, double x_m, double y_m, double distance_m,
                            double tilt_x, double tilt_y, double roll);

// Grey levels of the rendering.
constexpr std::uint8_t kBoardBlack = 20;
constexpr std::uint8_t kBoardWhite = 235;
constexpr std::uint8_t kBackground = 110;

// Camera `side` (kLeftCamera, kRightCamera) of `eye`: a width x height grey image (row-major,
// stride = width). The right camera sits the eye's baseline along the left one's +x, as the
// simulator's calibration file says (T = (-B, 0, 0)). Around the squares is a one-square white
// margin, as on a printed board, and beyond it the background.
std::vector<std::uint8_t> render_chessboard(const CameraRig& rig, std::size_t eye, std::size_t side,
                                            const Chessboard& board, const BoardPose& pose);

// Where inner corner (i, j) of the board appears in camera `side` (distorted pixel); false when
// it is behind the camera.
bool project_board_corner(const CameraRig& rig, std::size_t eye, std::size_t side,
                          const Chessboard& board, const BoardPose& pose, int i, int j, double& u,
                          double& v);

}  // namespace traverse::sim
