#include "firmware_like/boards/demo/demo_command.hpp"

#include <memory>
#include <ostream>

#include "firmware_like/boards/demo/demo_board.hpp"
#include "firmware_like/boards/demo/demo_types.hpp"
#include "firmware_like/boards/demo/hierarchy_table.hpp"
#include "firmware_like/rcs/channel_config.hpp"
#include "firmware_like/rcs/channel_store.hpp"
#include "firmware_like/rcs/clock.hpp"

namespace traverse::boards {

namespace {
std::string shm_suffix(const std::string& instance) {
  return instance.empty() ? std::string() : "." + instance;
}
}  // namespace

int run_demo_command(const DemoCommandOptions& options, const std::atomic<bool>& stop,
                     std::ostream& out, std::ostream& err) {
  if (!(options.seconds > 0.0)) {
    err << "error: --seconds must be positive\n";
    return 1;
  }
  // The board holds every channel, node and table: one allocation, at start-up.
  auto board = std::make_unique<DemoBoard>();
  std::string error;
  if (!board->init(options.config, shm_suffix(options.instance), &error)) {
    err << "error: " << error << "\n";
    return 1;
  }
  DemoRunOptions run;
  run.seconds = options.seconds;
  run.lockstep = options.lockstep;
  run.real_time_priority = !options.no_rt;
  run.live_status = !options.quiet;
  return board->run(run, stop, out);
}

int run_watch_command(const WatchCommandOptions& options, const std::atomic<bool>& stop,
                      std::ostream& out, std::ostream& err) {
  rcs::ChannelPlacement placement;
  rcs::ConfigError config_error;
  if (!rcs::load_channel_placement(options.config, demo_message_types(), placement, config_error)) {
    err << "error: " << config_error.to_string() << "\n";
    return 1;
  }
  // Attach only to the one channel watched, so a watcher never creates or needs anything else.
  rcs::ChannelPlacement watched;
  watched.source_file = placement.source_file;
  for (rcs::ChannelSpec& spec : placement.channels) {
    if (spec.name == options.channel)
      watched.channels.push_back(spec);
  }
  if (watched.channels.empty()) {
    err << "error: " << options.config << ": no channel named '" << options.channel << "'\n";
    return 1;
  }
  rcs::ChannelSpec& spec = watched.channels.front();
  if (spec.storage != rcs::ChannelStorage::kShm || spec.type_id != rcs::HierarchyStatus::kTypeId) {
    err << "error: " << options.config << ":" << spec.line << ": channel '" << spec.name
        << "' must be a HierarchyStatus channel in shared memory to be watched from outside\n";
    return 1;
  }
  spec.endpoint += shm_suffix(options.instance);

  rcs::ChannelStore store;
  std::string error;
  rcs::ChannelReader<rcs::HierarchyStatus> reader;
  if (!store.init(watched, rcs::ShmRole::kAttach, &error) ||
      !store.reader(spec.name, reader, &error)) {
    err << "error: " << error
        << "\n(is `traverse demo` running with the same config and --instance?)\n";
    return 1;
  }

  rcs::MonotonicClock clock;
  const rcs::Nanos start = clock.now();
  const auto end = start + static_cast<rcs::Nanos>(options.seconds * 1e9);
  rcs::HierarchyStatus hierarchy;
  bool seen = false;
  for (rcs::Nanos next = start; !stop.load() && next < end; next += rcs::kNanosPerSecond) {
    clock.sleep_until(next);
    const rcs::ReadResult result = reader.read(hierarchy);
    if (result.is_new())
      seen = true;
    out << "\n[watch " << spec.endpoint << ", generation " << result.generation << "]"
        << (result.is_new() ? "" : " (no new status)") << "\n";
    if (seen)
      print_hierarchy_table(hierarchy, out);
  }
  return 0;
}

}  // namespace traverse::boards
