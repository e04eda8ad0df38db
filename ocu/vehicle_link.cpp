#include "ocu/vehicle_link.hpp"

#include "firmware_like/msg/known_types.hpp"
#include "firmware_like/rcs/channel_config.hpp"
#include "firmware_like/record/replay_control.hpp"

namespace traverse::ocu {
namespace {

// The board whose process writes `channel`: channels are named after the node that writes them
// ("wm1.layers" is WM1's, "sp1_left.image" the left SP1's); any other (vehicle.status,
// executive.timing, operator.link) is read on the supervisor's board, where the bridges bring
// what it reads and the mission is run.
const boards::BoardSpec* writer_board(const boards::VehicleFile& file, const std::string& channel) {
  const std::string node = channel.substr(0, channel.find('.'));
  const boards::BoardSpec* supervisor = nullptr;
  for (const boards::BoardSpec& b : file.boards) {
    for (const std::string& n : b.nodes) {
      if (n == node)
        return &b;
      if (n == "supervisor")
        supervisor = &b;
    }
  }
  return supervisor;
}

// A replay (`traverse replay --step --share`) shares where it stands as "replay.state" beside
// the controller's channels; the page shows its step controls once that is attached. A live
// vehicle has none: the station then neither lists nor advertises it (replay_only_channel).
void add_replay_state(OcuVehicle& out) {
  rcs::ChannelSpec spec;
  spec.name = record::kReplayStateChannel;
  spec.type_name = record::ReplayState::kTypeName;
  spec.type_id = record::ReplayState::kTypeId;
  spec.message_size = sizeof(record::ReplayState);
  spec.storage = rcs::ChannelStorage::kShm;
  spec.endpoint = rcs::shared_channel_endpoint(spec.name, out.instance);
  if (spec.endpoint.empty())
    return;
  out.placement.channels.push_back(std::move(spec));
  out.split_endpoints.push_back("");
}

}  // namespace

bool replay_only_channel(std::string_view name) {
  return name == record::kReplayStateChannel;
}

bool load_ocu_vehicle(const std::string& path, const std::string& instance,
                      const std::string& board, OcuVehicle& out, std::string& error) {
  out = OcuVehicle{};
  rcs::ConfigError config_error;
  if (!boards::load_vehicle_file(path, out.file, config_error)) {
    error = config_error.to_string();
    return false;
  }
  if (!board.empty() && boards::find_board(out.file, board) == nullptr) {
    error = path + ": no board " + board + " in the vehicle file's split";
    return false;
  }
  out.share_channels = out.file.share_channels;
  out.instance = instance.empty() ? boards::share_instance_for(out.file, board) : instance;
  if (out.file.operator_link.present) {
    out.operator_listen = out.file.operator_link.listen;
    out.key_file = out.file.operator_link.key_file;
  }
  const std::string channels = out.file.config_dir + "/controller/channels.toml";
  rcs::ChannelPlacement placement;
  if (!rcs::load_channel_placement(channels, boards::known_message_types(), placement,
                                   config_error)) {
    error = config_error.to_string();
    return false;
  }
  if (out.share_channels) {
    // The vehicle image's own rule, so the names can never differ.
    if (!rcs::share_channels(placement, out.instance, error))
      return false;
    // A file with a board split may run whole or split: for the split, each channel also at
    // the board process that writes it, under that board's instance, so the eyes' images are
    // seen as well as the planner's maps. Whichever the running vehicle made is attached.
    out.split_endpoints.assign(placement.channels.size(), "");
    if (!out.file.boards.empty() && board.empty() && instance.empty()) {
      for (std::size_t i = 0; i < placement.channels.size(); ++i) {
        const rcs::ChannelSpec& spec = placement.channels[i];
        const boards::BoardSpec* b = writer_board(out.file, spec.name);
        if (b != nullptr && spec.storage == rcs::ChannelStorage::kShm)
          out.split_endpoints[i] = rcs::shared_channel_endpoint(
              spec.name, boards::share_instance_for(out.file, b->name));
      }
    }
    out.placement = std::move(placement);
    add_replay_state(out);
    return true;
  }
  // Not shared: only what the placement itself puts in shared memory can be seen.
  out.placement.source_file = placement.source_file;
  for (rcs::ChannelSpec& spec : placement.channels) {
    if (spec.storage != rcs::ChannelStorage::kShm)
      continue;
    spec.endpoint += out.instance.empty() ? "" : "." + out.instance;
    out.placement.channels.push_back(std::move(spec));
  }
  return true;
}

}  // namespace traverse::ocu
