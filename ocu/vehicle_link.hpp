// What the operator station reads of the vehicle it watches (issue 27 items 1 and 4; contract
// sections 2, 5 and 6): the vehicle file (firmware_like/boards/vehicle/vehicle_file.hpp), its
// controller's channel placement with the vehicle's shared-memory rule applied, so every channel
// the vehicle image shares is found by the same endpoint name, and the [operator] table: where
// the vehicle listens for operator commands and which key file it checks them with. Start-up
// code.
#pragma once

#include <string>

#include "firmware_like/boards/vehicle/vehicle_file.hpp"
#include "firmware_like/rcs/channel_spec.hpp"

namespace traverse::ocu {

struct OcuVehicle {
  boards::VehicleFile file;
  rcs::ChannelPlacement placement;  // every channel, endpoints as the vehicle image shares them
  bool share_channels = true;       // [ocu] share_channels: every channel in shared memory
  std::string operator_listen;      // [operator] listen: "a.b.c.d:port", empty when absent
  std::string key_file;             // [operator] key_file, resolved like the file's other paths
};

// The endpoint the vehicle image creates for `channel` (contract section 5):
// "/traverse-vehicle.<channel>" plus ".<instance>" when an instance is named.
std::string shared_endpoint(const std::string& channel, const std::string& instance);

// Loads `path` and its config_dir's controller/channels.toml; with share_channels every channel
// becomes an shm channel at shared_endpoint(), else only the placement's own shm channels are
// kept (their endpoints with ".<instance>" appended, as `traverse watch` does).
bool load_ocu_vehicle(const std::string& path, const std::string& instance, OcuVehicle& out,
                      std::string& error);

}  // namespace traverse::ocu
