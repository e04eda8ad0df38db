// What the operator station reads of the vehicle it watches (issue 27 items 1 and 4; contract
// sections 2, 5 and 6): the vehicle file (firmware_like/boards/vehicle/vehicle_file.hpp), its
// controller's channel placement with the vehicle's shared-memory rule applied, so every channel
// the vehicle image shares is found by the same endpoint name, and the [operator] table: where
// the vehicle listens for operator commands and which key file it checks them with. Start-up
// code.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "firmware_like/boards/vehicle/vehicle_file.hpp"
#include "firmware_like/rcs/channel_spec.hpp"

namespace traverse::ocu {

struct OcuVehicle {
  boards::VehicleFile file;
  rcs::ChannelPlacement placement;  // every channel, endpoints as the vehicle image shares them
  bool share_channels = false;      // [ocu] share_channels: every channel in shared memory
  std::string instance;             // the shared names' instance ("" none)
  // Per channel of `placement`, where the board split's writer makes it ("" none): tried when
  // the whole vehicle's endpoint is not there.
  std::vector<std::string> split_endpoints;
  std::string operator_listen;  // [operator] listen: "a.b.c.d:port", empty when absent
  std::string key_file;         // [operator] key_file, resolved like the file's other paths
};

// Loads `path` and its config_dir's controller/channels.toml. With [ocu] share_channels every
// channel is placed by rcs::share_channels, the rule the vehicle image applies, under
// `instance`, or when that is empty the vehicle's own (boards::share_instance_for: the file's
// instance, "-BOARD" for one board of the split); without it only the placement's own shm
// channels are kept (their endpoints with ".<instance>" appended, as `traverse watch` does).
// A vehicle file with a board split, and neither `board` nor `instance` given: each channel may
// also be attached on the board whose node writes it (named after it: "sp1_left.image" on the
// left eye's board), the rest on the supervisor's board, for a vehicle that runs split.
bool load_ocu_vehicle(const std::string& path, const std::string& instance,
                      const std::string& board, OcuVehicle& out, std::string& error);

// A channel only a replay shares (`traverse replay --share`: "replay.state"), never a live
// vehicle: the station lists and advertises it only while it is attached.
bool replay_only_channel(std::string_view name);

}  // namespace traverse::ocu
