#include "tools/vehicle_peek_command.hpp"

#include <cstdint>
#include <ostream>
#include <vector>

#include "firmware_like/boards/vehicle/vehicle_file.hpp"
#include "firmware_like/msg/known_types.hpp"
#include "firmware_like/rcs/channel_config.hpp"
#include "firmware_like/rcs/channel_store.hpp"
#include "firmware_like/rcs/clock.hpp"

namespace traverse::tools {

int run_peek_command(const PeekCommandOptions& options, const std::atomic<bool>& stop,
                     std::ostream& out, std::ostream& err) {
  boards::VehicleFile file;
  rcs::ConfigError config_error;
  if (!boards::load_vehicle_file(options.vehicle_file, file, config_error)) {
    err << "traverse peek: " << config_error.to_string() << "\n";
    return 1;
  }
  if (!file.share_channels) {
    err << "traverse peek: " << options.vehicle_file
        << ": [ocu] share_channels is off: the image shares no channel\n";
    return 1;
  }
  if (!options.board.empty() && boards::find_board(file, options.board) == nullptr) {
    err << "traverse peek: --board " << options.board << ": " << options.vehicle_file
        << " has no such board\n";
    return 1;
  }
  rcs::ChannelPlacement placement;
  const std::string channels = file.config_dir + "/controller/channels.toml";
  if (!rcs::load_channel_placement(channels, boards::known_message_types(), placement,
                                   config_error)) {
    err << "traverse peek: " << config_error.to_string() << "\n";
    return 1;
  }
  std::string error;
  if (!rcs::share_channels(placement, boards::share_instance_for(file, options.board), error)) {
    err << "traverse peek: " << error << "\n";
    return 1;
  }
  // Attach to the one channel peeked at, so the peek needs nothing else of the image.
  rcs::ChannelPlacement watched;
  watched.source_file = placement.source_file;
  for (const rcs::ChannelSpec& spec : placement.channels) {
    if (spec.name == options.channel)
      watched.channels.push_back(spec);
  }
  if (watched.channels.empty() || watched.channels.front().storage != rcs::ChannelStorage::kShm) {
    err << "traverse peek: " << channels << ": no shared channel named '" << options.channel
        << "'\n";
    return 1;
  }
  const rcs::ChannelSpec& spec = watched.channels.front();
  rcs::ChannelStore store;
  if (!store.init(watched, rcs::ShmRole::kAttach, &error)) {
    err << "traverse peek: " << error << "\n(is traverse-vehicle running with "
        << options.vehicle_file << (options.board.empty() ? "" : " --board " + options.board)
        << "?)\n";
    return 1;
  }
  const rcs::ChannelCore& core = *store.find(spec.name);
  std::vector<std::byte> message(core.message_size());
  std::vector<std::uintptr_t> scratch(core.scratch_words());
  std::uint64_t next = core.first_generation();
  std::uint64_t seen = 0;

  rcs::MonotonicClock clock;
  const rcs::Nanos start = clock.now();
  const rcs::Nanos end = start + static_cast<rcs::Nanos>(options.seconds * 1e9);
  for (rcs::Nanos at = start; !stop.load() && at < end; at += rcs::kNanosPerSecond) {
    clock.sleep_until(at);
    // A latest-value channel shows its newest message; a queued one every message since.
    std::uint64_t fresh = 0;
    for (;;) {
      const rcs::ReadResult r = core.read(next, message.data(), scratch.data());
      if (!r.is_new())
        break;
      fresh += 1 + r.missed;
    }
    seen += fresh;
    out << "peek " << spec.endpoint << ": " << spec.type_name << ", generation "
        << core.generation() << ", " << fresh << " new\n";
  }
  out << "peek: " << seen << " new messages on " << spec.name << " in " << options.seconds
      << " s\n";
  return 0;
}

}  // namespace traverse::tools
