// Bouguet's stereo rectification and the undistort-rectify maps, computed at start-up without
// OpenCV (paper section 3.1.1: the stereo engine "computes rectification to remove distortion";
// DESIGN.md section 3; docs/stereo.md "Rectification on the boards"). The same arithmetic as
// OpenCV 4.6's cv::stereoRectify (CALIB_ZERO_DISPARITY, the alpha StereoRectifier uses, the new
// image size = the calibrated one), cv::undistortPoints (5 fixed-point iterations) and
// cv::initUndistortRectifyMap, so a board rectifies as the host's StereoRectifier does; the tests
// hold the two to stated tolerances. Other OpenCV versions differ in details of stereoRectify
// (4.6 takes the mean focal length and spans its 9x9 border grid over 0..width in float); the
// host test pins those of the OpenCV the project builds with.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>

#include "perception/rectify/stereo_calibration.hpp"
#include "perception/stereo/reprojection.hpp"

namespace traverse::perception::rectify {

// What cv::stereoRectify returns, row-major.
struct Rectification {
  std::array<std::array<double, 9>, 2> rotation{};     // R1, R2: raw camera to rectified camera
  std::array<std::array<double, 12>, 2> projection{};  // P1, P2 (3x4)
  std::array<double, 16> q{};                          // disparity-to-depth
};

// cv::stereoRectify(M1, D1, M2, D2, size, R, T, R1, R2, P1, P2, Q, CALIB_ZERO_DISPARITY, alpha,
// size). alpha 0 (StereoRectifier's default) zooms so every output pixel is seen by both cameras;
// 1 keeps every input pixel; negative gives OpenCV's unscaled result.
Rectification stereo_rectify(const StereoCalibration& calibration, double alpha);

// The rectified left camera: focal length and principal point from P1, baseline from P2 (in the
// unit of T), as StereoRectifier::camera() gives them.
CameraModel rectified_camera(const Rectification& rectification);

// cv::undistortPoints for one pixel (R and P omitted): the normalised undistorted coordinates.
void undistort_point(const CameraIntrinsics& camera, double u, double v, double& x, double& y);

// Where rectified pixel (u, v) of `camera` samples its raw image (cv::initUndistortRectifyMap's
// per-pixel formula, in double precision). `inverse_rotation` is (P[0:3,0:3] R)^-1, row-major,
// from inverse_new_camera().
std::array<double, 9> inverse_new_camera(const std::array<double, 9>& rotation,
                                         const std::array<double, 12>& projection);
void rectified_to_raw(const CameraIntrinsics& camera, const std::array<double, 9>& inverse_rotation,
                      double u, double v, double& x, double& y);

// Fixed-point remap table of one camera, sized at start-up: per rectified pixel the raw pixel
// (x, y) as int16 and the 1/32-pixel fractions packed as fy * 32 + fx, exactly OpenCV's CV_16SC2
// map plus its CV_16UC1 interpolation index. Why fixed point rather than float maps: the maps are
// then the very ones StereoRectifier builds with OpenCV, so a board's rectified image equals the
// host's; 6 bytes a pixel instead of 8; and the remap runs on integers, which armhf boards do
// faster than float. 1/32 pixel (0.031 px) is finer than the matcher's 1/16-pixel disparities.
constexpr int kInterBits = 5;
constexpr int kInterTabSize = 1 << kInterBits;

struct RectifyMap {
  int width = 0;
  int height = 0;
  std::unique_ptr<std::int16_t[]> xy;         // 2 per pixel, row-major
  std::unique_ptr<std::uint16_t[]> fraction;  // 1 per pixel
};

// Start-up: cv::initUndistortRectifyMap(M, D, R, P, size, CV_16SC2, map1, map2) for `side`
// (0 left, 1 right). Allocates the tables.
void build_rectify_map(const StereoCalibration& calibration, const Rectification& rectification,
                       int side, RectifyMap& out);

}  // namespace traverse::perception::rectify
