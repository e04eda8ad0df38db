// Writes each simulated eye's stereo calibration as a real rig's would be (DESIGN.md sections 3
// and 8; paper section 3.1.1: the stereo engine "computes rectification to remove distortion"):
// OpenCV's stereo calibration YAML through cv::FileStorage with exactly the keys
// perception/stereo/stereo_rectifier reads: image_width, image_height, M1 D1 M2 D2 (camera matrix
// and distortion k1 k2 p1 p2 k3 of each camera), R and T (the right camera from the left,
// X_right = R X_left + T, in metres). OpenCV stays in the .cpp. Start-up only.
#pragma once

#include <cstddef>
#include <string>

#include "sim/camera/camera_rig.hpp"

namespace traverse::sim {

// False with `error` ("path: reason") when the file cannot be written.
bool write_stereo_calibration(const CameraRig& rig, std::size_t eye, const std::string& path,
                              std::string& error);

}  // namespace traverse::sim
