// POSE's settings from a TOML file (config/pose.toml): vehicle geometry, the filters' noises, the
// GPS gate and the slip thresholds (paper section 4; DESIGN.md section 6). Start-up only.
#pragma once

#include <span>
#include <string>
#include <string_view>

#include "firmware_like/rcs/config_params.hpp"
#include "mapping/pose_estimation/global_pose_estimator.hpp"
#include "mapping/pose_estimation/local_pose_estimator.hpp"

namespace traverse::mapping {

struct PoseConfig {
  LocalPoseConfig local;
  GlobalPoseConfig global;
};

// The descriptor rows of config/pose.toml (docs/config.md shows them as a table).
std::span<const rcs::Section<PoseConfig>> pose_params();

// Keys left out keep the values `out` already holds (the defaults). On a mistake `out` is
// untouched and `error` names the file, line and key.
bool load_pose_config(const std::string& path, PoseConfig& out, rcs::ConfigError& error);
bool parse_pose_config(std::string_view text, const std::string& source_name, PoseConfig& out,
                       rcs::ConfigError& error);

}  // namespace traverse::mapping
