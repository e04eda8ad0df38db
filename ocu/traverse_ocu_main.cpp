// traverse-ocu: the operator station (docs/ocu.md; DESIGN.md section 9; paper section 6). Serves
// its page and the Foxglove WebSocket protocol over what the vehicle image shares, and forwards
// operator commands to the vehicle; `traverse-ocu keygen` makes the operator key file.
#include <CLI/CLI.hpp>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <thread>

#include "firmware_like/rcs/operator_key.hpp"
#include "ocu/keygen.hpp"
#include "ocu/server.hpp"
#include "ocu/station.hpp"

namespace {

std::atomic<bool> g_stop{false};

void on_signal(int) {
  g_stop.store(true);
}

}  // namespace

int main(int argc, char** argv) {
  using namespace traverse::ocu;
  StationOptions station_options;
  ServerOptions server_options;
  server_options.web_dir = TRAVERSE_OCU_SOURCE_DIR "/web";
  server_options.vendor_dir = TRAVERSE_OCU_SOURCE_DIR "/node_modules/@noble/hashes";
  std::string key_out;
  std::uint32_t key_id = 1;
  bool key_force = false;

  CLI::App app{
      "traverse-ocu: the operator station (docs/ocu.md). Attaches read-only to the channels the\n"
      "vehicle image shares, serves its page and the Foxglove WebSocket protocol on one port,\n"
      "and forwards the operator's authenticated commands to the vehicle by UDP. Never inside\n"
      "the control loop: a slow or hostile client cannot stall a cycle."};
  app.add_option("--vehicle", station_options.vehicle_file,
                 "the vehicle file the vehicle image runs with (config/vehicle/NAME.toml)");
  app.add_option("--port", server_options.port, "HTTP and WebSocket port (0: any free one)")
      ->check(CLI::Range(0, 65535));
  app.add_option("--bind", server_options.bind,
                 "address to listen on (127.0.0.1; the robot's address to serve the field)");
  app.add_option("--instance", station_options.instance,
                 "the shared-memory names' instance (default: the vehicle file's [ocu] instance)");
  app.add_option("--board", station_options.board,
                 "watch one board of the vehicle file's split (as traverse-vehicle --board NAME)");
  app.add_option("--web", server_options.web_dir, "the page's folder (default: ocu/web)");
  app.add_option("--vendor", server_options.vendor_dir,
                 "the @noble/hashes package served as /vendor/noble-hashes/ (default: "
                 "ocu/node_modules/@noble/hashes, installed by toolchain/setup.sh)");
  app.add_flag("--view-needs-key", server_options.view_needs_key,
               "viewing needs the operator key too (default: anyone may view; commands always "
               "need it)");
  app.add_option("--rate", station_options.rate_hz, "channel reads per second (5-10 Hz)")
      ->check(CLI::Range(1.0, 50.0));
  CLI::App* keygen_command =
      app.add_subcommand("keygen", "write a new operator key file (mode 0600; docs/security.md)");
  keygen_command->add_option("--out", key_out, "the key file to write")->required();
  keygen_command->add_option("--key-id", key_id, "the key's id, 1..4294967295 (default 1)")
      ->check(CLI::Range(1u, 4294967295u));
  keygen_command->add_flag("--force", key_force, "replace an existing key file");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }

  std::string error;
  if (keygen_command->parsed()) {
    traverse::rcs::WireKey key;
    if (!keygen(key_out, key_id, key_force, key, error)) {
      std::fprintf(stderr, "traverse-ocu keygen: %s\n", error.c_str());
      return 1;
    }
    std::printf("traverse-ocu keygen: wrote key %u to %s (mode 0600)\n", key.id, key_out.c_str());
    return 0;
  }
  if (station_options.vehicle_file.empty()) {
    std::fprintf(stderr, "traverse-ocu: --vehicle FILE is required (or the keygen command)\n");
    return 2;
  }

  Station station;
  if (!station.init(station_options, error)) {
    std::fprintf(stderr, "traverse-ocu: %s\n", error.c_str());
    return 1;
  }
  server_options.operator_listen = station.vehicle().operator_listen;
  server_options.name = "traverse-ocu (" + station.vehicle().file.name + ")";
  if (server_options.view_needs_key) {
    traverse::rcs::WireKey key;
    traverse::rcs::ConfigError key_error;
    if (station.vehicle().key_file.empty() ||
        !traverse::rcs::load_operator_key(station.vehicle().key_file, key, key_error)) {
      std::fprintf(stderr, "traverse-ocu: --view-needs-key needs the vehicle's key file: %s\n",
                   station.vehicle().key_file.empty() ? "the vehicle file names none"
                                                      : key_error.to_string().c_str());
      return 1;
    }
    server_options.view_token = view_token(key.bytes);
  }
  Server server(station);
  if (!server.start(server_options, error)) {
    std::fprintf(stderr, "traverse-ocu: %s\n", error.c_str());
    return 1;
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  std::signal(SIGPIPE, SIG_IGN);
  std::printf(
      "traverse-ocu: serving http://%s:%d/ for vehicle %s: %zu topics over %zu "
      "channels%s%s\n",
      server_options.bind.c_str(), server.port(), station.vehicle().file.name.c_str(),
      station.topics().size(), station.vehicle().placement.channels.size(),
      server_options.operator_listen.empty() ? ", no [operator] listen: commands refused"
                                             : ", commands to ",
      server_options.operator_listen.c_str());
  std::fflush(stdout);
  std::thread reader([&] { station.run(g_stop, server); });
  reader.join();
  server.stop();
  std::printf(
      "traverse-ocu: stopped (%llu commands forwarded, %llu messages dropped for slow "
      "clients)\n",
      static_cast<unsigned long long>(server.commands_forwarded()),
      static_cast<unsigned long long>(server.messages_dropped()));
  return 0;
}
