// The SP1 stereo config file, config/stereo.toml (paper section 3.1.1; DESIGN.md sections 1 and
// 3): matcher parameters, the camera's mounting pose and the calibration file to rectify with.
// Start-up code only; mistakes come back as file:line:column: key errors (docs/stereo.md).
#pragma once

#include <span>
#include <string>
#include <string_view>

#include "firmware_like/rcs/config_params.hpp"
#include "perception/stereo/disparity_matcher.hpp"
#include "perception/stereo/reprojection.hpp"

namespace traverse::perception {

struct StereoConfig {
  MatcherParams matcher;
  MountingPose mount;  // angles in radians here, degrees in the file
  double max_range_m = 15.0;
  std::string calibration;  // OpenCV FileStorage file (docs/stereo.md); relative to the config
  // The operator's camera view (msg::CameraImage, issue 27): at most one left image this often.
  double image_period_s = 0.2;
};

// The descriptor rows of config/stereo.toml (docs/config.md).
std::span<const rcs::Section<StereoConfig>> stereo_params();

// On failure `out` is unchanged.
bool load_stereo_config(const std::string& path, StereoConfig& out, rcs::ConfigError& error);
bool parse_stereo_config(std::string_view text, const std::string& source_name, StereoConfig& out,
                         rcs::ConfigError& error);

}  // namespace traverse::perception
