// The controller's configuration as Foxglove parameters (getParameters/parameterValues): every
// key of every TOML file the controller reads from its config folder (supervisor.toml,
// planner.toml, controller/channels.toml...), named "/FILE/TABLE.KEY" with the file's path under
// the folder without ".toml" (arrays of tables get "[i]"). Read once at start-up, so the values
// are those the vehicle started with, not changes made since (docs/ocu.md "Parameters"). Read-only:
// the vehicle takes a changed value only through an authenticated write_buffer command.
#pragma once

#include <string>
#include <vector>

#include "ocu/foxglove_protocol.hpp"

namespace traverse::ocu {

// Files that do not parse are skipped, each named in `warnings`. Sorted by name.
std::vector<ParameterValue> load_config_parameters(const std::string& config_dir,
                                                   std::vector<std::string>& warnings);

// The TOML text of one file as parameters named "/PREFIX/KEY" (the reader above, for tests).
bool toml_parameters(const std::string& text, const std::string& prefix,
                     std::vector<ParameterValue>& out, std::string& error);

}  // namespace traverse::ocu
