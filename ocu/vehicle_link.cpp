#include "ocu/vehicle_link.hpp"

#include "firmware_like/msg/known_types.hpp"
#include "firmware_like/rcs/channel_config.hpp"
#include "firmware_like/rcs/config_file.hpp"
#include "firmware_like/rcs/endpoint.hpp"

namespace traverse::ocu {
namespace {

std::string resolve(const std::string& file, const std::string& path) {
  if (path.empty() || path.front() == '/')
    return path;
  const std::size_t slash = file.find_last_of('/');
  return slash == std::string::npos ? path : file.substr(0, slash + 1) + path;
}

// [operator] and [ocu], read here until the vehicle file's loader knows them: the loader
// refuses unknown tables, so a file that has them is read by both.
bool read_operator_tables(const std::string& path, OcuVehicle& out, rcs::ConfigError& error) {
  rcs::ConfigDocument doc;
  if (!doc.load_file(path, error))
    return false;
  const rcs::ConfigTable root = doc.root();
  if (root.has("operator")) {
    rcs::ConfigTable t;
    if (!root.required_table("operator", t, error) ||
        !t.optional_string("listen", out.operator_listen, error) ||
        !t.optional_string("key_file", out.key_file, error))
      return false;
    rcs::Ipv4Endpoint endpoint;
    if (!out.operator_listen.empty() &&
        (!rcs::parse_ipv4_endpoint(out.operator_listen, endpoint) || endpoint.port == 0)) {
      error = t.error_at("listen", "must be \"a.b.c.d:port\" with port 1..65535");
      return false;
    }
    out.key_file = resolve(path, out.key_file);
  }
  if (root.has("ocu")) {
    rcs::ConfigTable t;
    if (!root.required_table("ocu", t, error) ||
        !t.optional_bool("share_channels", out.share_channels, error))
      return false;
  }
  return true;
}

}  // namespace

std::string shared_endpoint(const std::string& channel, const std::string& instance) {
  return "/traverse-vehicle." + channel + (instance.empty() ? "" : "." + instance);
}

bool load_ocu_vehicle(const std::string& path, const std::string& instance, OcuVehicle& out,
                      std::string& error) {
  out = OcuVehicle{};
  rcs::ConfigError config_error;
  if (!boards::load_vehicle_file(path, out.file, config_error) ||
      !read_operator_tables(path, out, config_error)) {
    error = config_error.to_string();
    return false;
  }
  const std::string channels = out.file.config_dir + "/controller/channels.toml";
  rcs::ChannelPlacement placement;
  if (!rcs::load_channel_placement(channels, boards::known_message_types(), placement,
                                   config_error)) {
    error = config_error.to_string();
    return false;
  }
  out.placement.source_file = placement.source_file;
  for (rcs::ChannelSpec spec : placement.channels) {
    if (out.share_channels) {
      spec.storage = rcs::ChannelStorage::kShm;
      spec.endpoint = shared_endpoint(spec.name, instance);
    } else if (spec.storage == rcs::ChannelStorage::kShm) {
      spec.endpoint += instance.empty() ? "" : "." + instance;
    } else {
      continue;
    }
    out.placement.channels.push_back(std::move(spec));
  }
  return true;
}

}  // namespace traverse::ocu
