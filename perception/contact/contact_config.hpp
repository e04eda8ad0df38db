// The SPc contact config file, config/contact.toml (paper section 3.1; DESIGN.md section 1): the
// footprint and bumper, the infrared sensors' mounting, and the slip and resistance thresholds.
// Start-up code only; mistakes come back as file:line:column: key errors (docs/contact.md).
#pragma once

#include <span>
#include <string>
#include <string_view>

#include "firmware_like/rcs/config_params.hpp"
#include "perception/contact/contact_detector.hpp"

namespace traverse::perception {

// The descriptor rows of config/contact.toml (docs/config.md).
std::span<const rcs::Section<ContactParams>> contact_params();

// Angles are in degrees in the file, radians in ContactParams. On failure `out` is unchanged.
bool load_contact_config(const std::string& path, ContactParams& out, rcs::ConfigError& error);
bool parse_contact_config(std::string_view text, const std::string& source_name, ContactParams& out,
                          rcs::ConfigError& error);

}  // namespace traverse::perception
