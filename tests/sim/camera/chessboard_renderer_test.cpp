// The simulated chessboard (sim/camera/chessboard_renderer; docs/stereo.md "Calibrating a stereo
// pair") with known answers: a board square on to the left camera at 1 m puts its first inner
// corner where the pinhole model says, with black and white squares on the right sides of it,
// the white margin around the squares and the background beyond; the right camera sees the same
// corner f B / Z pixels further left; with radial distortion the corner moves where
// CameraRig::project puts it.
#include "sim/camera/chessboard_renderer.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace traverse::sim {
namespace {

std::uint8_t at(const std::vector<std::uint8_t>& image, const CameraRig& rig, double u, double v) {
  const long x = std::lround(u), y = std::lround(v);
  return image[static_cast<std::size_t>(y * rig.width() + x)];
}

// The four pixels diagonally 3 px from a corner: the board's pattern around inner corner (0, 0)
// is black towards +x +y (square 0,0) and -x -y, white on the other diagonal.
void expect_corner_at(const std::vector<std::uint8_t>& image, const CameraRig& rig, double u,
                      double v, bool board_upright = true) {
  const std::uint8_t dark = board_upright ? kBoardBlack : kBoardWhite;
  const std::uint8_t light = board_upright ? kBoardWhite : kBoardBlack;
  EXPECT_EQ(at(image, rig, u + 3, v + 3), dark) << u << "," << v;
  EXPECT_EQ(at(image, rig, u - 3, v - 3), dark) << u << "," << v;
  EXPECT_EQ(at(image, rig, u + 3, v - 3), light) << u << "," << v;
  EXPECT_EQ(at(image, rig, u - 3, v + 3), light) << u << "," << v;
}

TEST(ChessboardRenderer, SquareOnBoardLandsWhereThePinholeSays) {
  const CameraRig rig;  // the default rig: 512x384, no distortion
  const Chessboard board{9, 6, 0.05};
  const BoardPose pose = board_pose_facing(board, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0);
  // The first inner corner is 4 squares left and 2.5 up of the centre.
  EXPECT_NEAR(pose.origin[0], -0.2, 1e-12);
  EXPECT_NEAR(pose.origin[1], -0.125, 1e-12);
  const double f = rig.focal_px();
  const double u0 = rig.cx() + f * -0.2, v0 = rig.cy() + f * -0.125;
  double u = 0, v = 0;
  ASSERT_TRUE(project_board_corner(rig, 0, kLeftCamera, board, pose, 0, 0, u, v));
  EXPECT_NEAR(u, u0, 1e-9);
  EXPECT_NEAR(v, v0, 1e-9);

  const std::vector<std::uint8_t> left = render_chessboard(rig, 0, kLeftCamera, board, pose);
  ASSERT_EQ(left.size(), static_cast<std::size_t>(rig.width() * rig.height()));
  expect_corner_at(left, rig, u0, v0);
  // Square (-1, -1) is the last of the squares; beyond it the white margin, then background.
  const double square_px = f * 0.05;
  EXPECT_EQ(at(left, rig, u0 - 0.5 * square_px, v0 - 0.5 * square_px), kBoardBlack);
  EXPECT_EQ(at(left, rig, u0 - 1.5 * square_px, v0 - 0.5 * square_px), kBoardWhite);
  EXPECT_EQ(at(left, rig, u0 - 2.5 * square_px, v0 - 0.5 * square_px), kBackground);
  // Along a row the edge at u0 is crossed within a pixel: white (square -1, 0) left of it,
  // black (square 0, 0) right of it, a blend of the supersamples between.
  EXPECT_EQ(at(left, rig, std::floor(u0) - 1.0, v0 + 5), kBoardWhite);
  EXPECT_EQ(at(left, rig, std::floor(u0) + 2.0, v0 + 5), kBoardBlack);
  const int blended =
      at(left, rig, std::floor(u0), v0 + 5) + at(left, rig, std::floor(u0) + 1, v0 + 5);
  EXPECT_GT(blended, kBoardBlack + kBoardBlack);
  EXPECT_LT(blended, kBoardWhite + kBoardWhite);

  // The right camera: B to the right, so the corner is f B / Z further left.
  const double baseline = rig.config().eyes[0].baseline_m;
  const std::vector<std::uint8_t> right = render_chessboard(rig, 0, kRightCamera, board, pose);
  ASSERT_TRUE(project_board_corner(rig, 0, kRightCamera, board, pose, 0, 0, u, v));
  EXPECT_NEAR(u, u0 - f * baseline / 1.0, 1e-9);
  EXPECT_NEAR(v, v0, 1e-9);
  expect_corner_at(right, rig, u, v);
}

TEST(ChessboardRenderer, DistortionMovesCornersAsTheRigProjects) {
  CameraRigConfig config = default_camera_rig();
  config.k1 = -0.2;
  const CameraRig rig(config);
  const Chessboard board{9, 6, 0.05};
  const BoardPose pose = board_pose_facing(board, 0.05, 0.02, 0.8, 0.3, -0.2, 0.1);
  for (int i : {0, 4, 8}) {
    for (int j : {0, 5}) {
      double u = 0, v = 0;
      ASSERT_TRUE(project_board_corner(rig, 0, kLeftCamera, board, pose, i, j, u, v));
      // The same point through the undistorted pinhole lies elsewhere (k1 pulls it inwards).
      const double xn = (u - rig.cx()) / rig.focal_px(), yn = (v - rig.cy()) / rig.focal_px();
      double px = 0, py = 0;
      rig.unproject(u, v, px, py);
      EXPECT_GT(std::hypot(px, py), std::hypot(xn, yn));
    }
  }
  double u = 0, v = 0;
  ASSERT_TRUE(project_board_corner(rig, 0, kLeftCamera, board, pose, 0, 0, u, v));
  const std::vector<std::uint8_t> left = render_chessboard(rig, 0, kLeftCamera, board, pose);
  // Tilted and turned by 0.1 rad the quadrants 3 px out along the diagonals stay on their
  // squares (a square is about 20 px here).
  expect_corner_at(left, rig, u, v);
}

}  // namespace
}  // namespace traverse::sim
