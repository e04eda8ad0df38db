// A stand-in for the vehicle image in the operator station's fast tests: creates every channel of
// the vehicle file's placement in shared memory by the vehicle's rule (ocu/vehicle_link.hpp) and
// writes known messages into them at 20 Hz (every node's status, a pose driving a circle, a plan,
// map layers with a known pattern, timing), and counts the datagrams it receives on the [operator]
// listen address, so the station and its clients are tested without the simulator. The real
// vehicle is used by the hardware-in-the-loop tests (tests/ocu/ocu_*_hil).
//   ocu_fake_vehicle --vehicle FILE [--instance NAME] [--seconds S] [--datagrams-out FILE]
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <memory>
#include <thread>

#include "firmware_like/msg/catalog.hpp"
#include "firmware_like/rcs/channel_store.hpp"
#include "firmware_like/rcs/clock.hpp"
#include "firmware_like/rcs/endpoint.hpp"
#include "firmware_like/rcs/kernel_messages.hpp"
#include "ocu/vehicle_link.hpp"

namespace {

std::atomic<bool> g_stop{false};
void on_signal(int) {
  g_stop.store(true);
}

// The store binds one writer per channel, once; this writes through the channel's core after the
// same type check, every cycle.
template <class T>
void write_if(traverse::rcs::ChannelStore& store, const std::string& name, const T& message) {
  traverse::rcs::ChannelCore* core = store.find(name);
  if (core != nullptr && traverse::rcs::channel_carries<T>(*core))
    core->write(&message);
}

}  // namespace

int main(int argc, char** argv) {
  using namespace traverse;
  std::string vehicle_file, instance, datagrams_out;
  double seconds = 60.0;
  CLI::App app{"ocu_fake_vehicle: known messages in the vehicle's shared channels (tests/ocu)"};
  app.add_option("--vehicle", vehicle_file)->required();
  app.add_option("--instance", instance);
  app.add_option("--seconds", seconds);
  app.add_option("--datagrams-out", datagrams_out,
                 "append one line per datagram received: its size in bytes");
  CLI11_PARSE(app, argc, argv);

  ocu::OcuVehicle vehicle;
  std::string error;
  if (!ocu::load_ocu_vehicle(vehicle_file, instance, "", vehicle, error)) {
    std::fprintf(stderr, "ocu_fake_vehicle: %s\n", error.c_str());
    return 1;
  }
  // A live vehicle never shares a replay's own channel.
  std::erase_if(vehicle.placement.channels,
                [](const rcs::ChannelSpec& c) { return ocu::replay_only_channel(c.name); });
  auto store = std::make_unique<rcs::ChannelStore>();
  if (!store->init(vehicle.placement, rcs::ShmRole::kCreate, &error)) {
    std::fprintf(stderr, "ocu_fake_vehicle: %s\n", error.c_str());
    return 1;
  }
  int udp = -1;
  if (!vehicle.operator_listen.empty()) {
    rcs::Ipv4Endpoint endpoint;
    rcs::parse_ipv4_endpoint(vehicle.operator_listen, endpoint);
    udp = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK, 0);
    sockaddr_in at{};
    at.sin_family = AF_INET;
    at.sin_port = htons(endpoint.port);
    at.sin_addr.s_addr = htonl(endpoint.address);
    if (::bind(udp, reinterpret_cast<const sockaddr*>(&at), sizeof(at)) != 0) {
      std::fprintf(stderr, "ocu_fake_vehicle: bind %s: %s\n", vehicle.operator_listen.c_str(),
                   std::strerror(errno));
      return 1;
    }
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  std::printf("ocu_fake_vehicle: %zu channels created\n", store->channel_count());
  std::fflush(stdout);

  rcs::MonotonicClock clock;
  const rcs::Nanos start = clock.now();
  auto layers = std::make_unique<msg::MapLayers>();
  auto surface = std::make_unique<msg::MapSurface>();
  auto image = std::make_unique<msg::CameraImage>();
  std::uint64_t cycle = 0;
  for (rcs::Nanos next = start; !g_stop.load() && static_cast<double>(next - start) < seconds * 1e9;
       next += 50'000'000) {
    clock.sleep_until(next);
    const rcs::Nanos now = clock.now();
    const double t = static_cast<double>(now - start) * 1e-9;
    ++cycle;
    for (std::size_t i = 0; i < store->channel_count(); ++i) {
      const rcs::ChannelSpec& spec = store->spec_at(i);
      if (spec.type_id != rcs::NodeStatus::kTypeId)
        continue;
      rcs::NodeStatus s;
      const std::string node = spec.name.substr(0, spec.name.find('.'));
      std::snprintf(s.name, sizeof(s.name), "%s", node.c_str());
      s.state = node == "sp2" ? rcs::NodeState::kDone : rcs::NodeState::kExec;
      s.heartbeat = cycle;
      s.cycle_mean_ns = 100'000;
      s.cycle_max_ns = 250'000;
      write_if(*store, spec.name, s);
    }
    msg::LocalPose pose;
    pose.stamp_ns = now;
    pose.sequence = cycle;
    pose.x_m = 5.0 * std::cos(t * 0.2);
    pose.y_m = 5.0 * std::sin(t * 0.2);
    pose.yaw_rad = t * 0.2 + M_PI / 2;
    pose.speed_mps = 1.0;
    pose.valid = 1;
    write_if(*store, "pose.local", pose);
    msg::GlobalPose global;
    global.stamp_ns = now;
    global.easting_m = 500000.0 + pose.x_m;
    global.northing_m = 4400000.0 + pose.y_m;
    global.transform_x_m = 500000.0;
    global.transform_y_m = 4400000.0;
    global.utm_zone = 18;
    global.valid = 1;
    write_if(*store, "pose.global", global);
    msg::VehicleStatus status;
    status.stamp_ns = now;
    status.commanded_left_mps = 0.9;
    status.commanded_right_mps = 1.1;
    write_if(*store, "vehicle.status", status);
    msg::DriveCommand drive;
    drive.stamp_ns = now;
    drive.sequence = cycle;
    drive.speed_mps = 1.0;
    drive.mode = msg::DriveMode::kVelocity;
    write_if(*store, "drive.command", drive);
    if (cycle % 10 == 1) {
      msg::WaypointList plan;
      plan.stamp_ns = now;
      plan.generation = cycle;
      plan.count = 20;
      for (int i = 0; i < 20; ++i)
        plan.points[i] = msg::Waypoint{static_cast<float>(0.6 * i), static_cast<float>(0.1 * i)};
      write_if(*store, "waypoints", plan);
      // WM1: cost rises with the column, so a picture of it is a known ramp.
      layers->stamp_ns = now;
      layers->generation = cycle;
      layers->level = msg::MapLevel::kWm1;
      layers->frame = msg::MapFrame::kLocal;
      layers->origin_x_m = -20.0;
      layers->origin_y_m = -20.0;
      layers->cell_size_m = 0.2;
      for (int l = 0; l < msg::kMapLayerCount; ++l)
        for (int i = 0; i < msg::kLocalGridSize * msg::kLocalGridSize; ++i)
          layers->cells[l][i] = static_cast<std::uint8_t>((i % msg::kLocalGridSize) + l);
      write_if(*store, "wm1.layers", *layers);
      layers->level = msg::MapLevel::kWm2;
      layers->frame = msg::MapFrame::kGlobal;
      layers->origin_x_m = 500000.0 - 60.0;
      layers->origin_y_m = 4400000.0 - 60.0;
      layers->cell_size_m = 0.6;
      write_if(*store, "wm2.layers", *layers);
      // WM1's surface: confidence rising northward, a ground 1 m higher in the east half, unknown
      // in the south-west quarter.
      surface->stamp_ns = now;
      surface->generation = cycle;
      surface->origin_x_m = -20.0;
      surface->origin_y_m = -20.0;
      surface->cell_size_m = 0.2;
      for (int i = 0; i < msg::kLocalGridSize * msg::kLocalGridSize; ++i) {
        const int row = i / msg::kLocalGridSize, col = i % msg::kLocalGridSize;
        surface->confidence[i] = static_cast<std::uint8_t>(row);
        surface->elevation_cm[i] = row < 100 && col < 100
                                       ? msg::kElevationUnknown
                                       : static_cast<std::int16_t>(col >= 100 ? 100 : 0);
      }
      write_if(*store, "wm1.surface", *surface);
      // The left eye: a 64 x 48 gradient, red across, green down.
      image->stamp_ns = now;
      image->generation = cycle;
      image->width = 64;
      image->height = 48;
      image->colour = 1;
      for (int y = 0; y < 48; ++y)
        for (int x = 0; x < 64; ++x) {
          std::uint8_t* p = image->pixels + 3 * (y * 64 + x);
          p[0] = static_cast<std::uint8_t>(4 * x);
          p[1] = static_cast<std::uint8_t>(5 * y);
          p[2] = 128;
        }
      write_if(*store, "sp1_left.image", *image);
      msg::ExecutiveTiming timing;
      timing.stamp_ns = now;
      timing.node_count = 2;
      std::snprintf(timing.nodes[0].name, sizeof(timing.nodes[0].name), "comms");
      timing.nodes[0].compute_p99_ns = 50'000;
      std::snprintf(timing.nodes[1].name, sizeof(timing.nodes[1].name), "wm1");
      timing.nodes[1].compute_p99_ns = 3'000'000;
      write_if(*store, "executive.timing", timing);
    }
    if (udp >= 0) {
      char buffer[65536];
      ssize_t n;
      while ((n = ::recv(udp, buffer, sizeof(buffer), 0)) > 0) {
        if (!datagrams_out.empty())
          std::ofstream(datagrams_out, std::ios::app) << n << "\n";
      }
    }
  }
  return 0;
}
