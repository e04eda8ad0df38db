#include "sim/vehicle/vehicle_params.hpp"

namespace traverse::sim {

// Not descriptor rows: these two keys are comms.toml's parameters, defined (and shown in
// docs/config.md) by the comms interface's rows; the simulator only borrows them, ignoring the
// file's other keys, so that the simulated vehicle and the controller agree on them.

bool load_vehicle_limits(const std::string& comms_path, VehicleParams& params,
                         rcs::ConfigError& error) {
  rcs::ConfigDocument document;
  if (!document.load_file(comms_path, error))
    return false;
  const rcs::ConfigTable root = document.root();
  if (!root.has("limits"))
    return true;
  rcs::ConfigTable limits;
  return root.required_table("limits", limits, error) &&
         limits.optional_number("wheel_track_m", 0.05, 5.0, params.track_m, error) &&
         limits.optional_number("max_speed_mps", 0.05, 20.0, params.max_wheel_speed_mps, error);
}

}  // namespace traverse::sim
