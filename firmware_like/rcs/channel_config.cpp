#include "firmware_like/rcs/channel_config.hpp"

#include <cstring>
#include <utility>

#include "firmware_like/rcs/endpoint.hpp"

namespace traverse::rcs {

// ---- the channel placement file ----

namespace {

constexpr std::string_view kTopLevelKeys[] = {"channel"};
constexpr std::string_view kChannelKeys[] = {"name",  "type",    "mode",
                                             "queue", "storage", "endpoint"};
constexpr std::string_view kModes[] = {"latest", "queued"};        // ChannelMode order
constexpr std::string_view kStorages[] = {"local", "shm", "udp"};  // ChannelStorage order
// POSIX allows NAME_MAX (255) characters including the leading '/'.
constexpr std::size_t kMaxShmNameLength = 255;

bool is_name_char(char c) {
  return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '.';
}
bool is_alnum(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9');
}

bool valid_channel_name(std::string_view name) {
  if (name.empty() || name.size() > kMaxChannelNameLength)
    return false;
  for (char c : name) {
    if (!is_name_char(c))
      return false;
  }
  return true;
}

bool valid_shm_name(std::string_view name) {
  if (name.size() < 2 || name.size() > kMaxShmNameLength || name[0] != '/')
    return false;
  for (char c : name.substr(1)) {
    if (!is_alnum(c) && c != '_' && c != '.' && c != '-')
      return false;
  }
  return true;
}

// The UDP driver's own rule (rcs/endpoint.hpp): numeric IPv4 or localhost, no DNS, and a port a
// peer can be reached at (1..65535). A hostname here would pass start-up checks and then fail to
// open in the bridge, so it is refused with the placement's file and line instead.
bool valid_udp_endpoint(std::string_view endpoint) {
  return valid_udp_peer_endpoint(endpoint);
}

std::string known_type_list(std::span<const MessageTypeInfo> types) {
  if (types.empty())
    return "this program knows no message types";
  std::string out = "known: ";
  for (std::size_t i = 0; i < types.size(); ++i) {
    if (i > 0)
      out += ", ";
    out += types[i].name;
  }
  return out;
}

bool read_placement(const ConfigDocument& document, std::span<const MessageTypeInfo> types,
                    ChannelPlacement& out, ConfigError& error) {
  const ConfigTable root = document.root();
  if (!root.check_keys(kTopLevelKeys, error))
    return false;
  std::vector<ConfigTable> tables;
  if (!root.table_array("channel", tables, error))
    return false;

  ChannelPlacement placement;
  placement.source_file = document.source_name();
  std::vector<int> name_lines;  // parallel to placement.channels, for duplicate messages
  for (const ConfigTable& table : tables) {
    if (!table.check_keys(kChannelKeys, error))
      return false;
    ChannelSpec spec;
    spec.line = table.line();

    if (!table.required_string("name", spec.name, error))
      return false;
    if (!valid_channel_name(spec.name)) {
      error =
          table.error_at("name", "must be 1.." + std::to_string(kMaxChannelNameLength) +
                                     " characters of [a-z0-9_.] (got " + quoted(spec.name) + ")");
      return false;
    }
    for (std::size_t i = 0; i < placement.channels.size(); ++i) {
      if (placement.channels[i].name == spec.name) {
        error = table.error_at("name", "duplicate channel name " + quoted(spec.name) +
                                           " (first declared at line " +
                                           std::to_string(name_lines[i]) + ")");
        return false;
      }
    }

    if (!table.required_string("type", spec.type_name, error))
      return false;
    const MessageTypeInfo* type = nullptr;
    for (const MessageTypeInfo& info : types) {
      if (spec.type_name == info.name) {
        type = &info;
        break;
      }
    }
    if (type == nullptr) {
      error = table.error_at("type", "unknown message type " + quoted(spec.type_name) + " (" +
                                         known_type_list(types) + ")");
      return false;
    }
    spec.type_id = type->id;
    spec.message_size = type->size;

    std::size_t mode = 0;
    if (!table.required_choice("mode", kModes, mode, error))
      return false;
    spec.mode = static_cast<ChannelMode>(mode);

    if (spec.mode == ChannelMode::kQueued && !table.has("queue")) {
      error = table.error_at("queue", "missing required key (a queued channel needs its length)");
      return false;
    }
    spec.slots = kDefaultLatestSlots;
    if (!table.optional_integer<std::uint32_t>("queue", 1, kMaxChannelSlots, spec.slots, error)) {
      return false;
    }

    std::size_t storage = 0;
    if (!table.required_choice("storage", kStorages, storage, error))
      return false;
    spec.storage = static_cast<ChannelStorage>(storage);

    if (spec.storage == ChannelStorage::kLocal) {
      if (table.has("endpoint")) {
        error = table.error_at("endpoint", "not allowed for storage \"local\"");
        return false;
      }
    } else {
      const char* storage_name = spec.storage == ChannelStorage::kShm ? "shm" : "udp";
      if (!table.has("endpoint")) {
        error = table.error_at("endpoint", std::string("missing required key (storage ") +
                                               quoted(storage_name) + " needs an endpoint)");
        return false;
      }
      if (!table.required_string("endpoint", spec.endpoint, error))
        return false;
      if (spec.storage == ChannelStorage::kShm && !valid_shm_name(spec.endpoint)) {
        error = table.error_at("endpoint",
                               "shm segment name must be '/' then 1..254 characters of "
                               "[A-Za-z0-9_.-] (got " +
                                   quoted(spec.endpoint) + ")");
        return false;
      }
      if (spec.storage == ChannelStorage::kUdp && !valid_udp_endpoint(spec.endpoint)) {
        error = table.error_at(
            "endpoint",
            "udp endpoint must be \"a.b.c.d:port\" or \"localhost:port\" with port 1..65535 (got " +
                quoted(spec.endpoint) + ")");
        return false;
      }
      // Two channels in one segment would overwrite each other; udp endpoints may be shared
      // (the datagram header says which channel).
      for (std::size_t i = 0; spec.storage == ChannelStorage::kShm && i < placement.channels.size();
           ++i) {
        const ChannelSpec& other = placement.channels[i];
        if (other.storage == ChannelStorage::kShm && other.endpoint == spec.endpoint) {
          error = table.error_at("endpoint", "shm segment " + quoted(spec.endpoint) +
                                                 " already used by channel " + quoted(other.name) +
                                                 " (line " + std::to_string(other.line) + ")");
          return false;
        }
      }
    }
    name_lines.push_back(table.line_of("name"));
    placement.channels.push_back(std::move(spec));
  }
  out = std::move(placement);
  return true;
}

}  // namespace

bool valid_share_instance(std::string_view instance) {
  if (instance.empty() || instance.size() > kMaxShareInstanceLength)
    return false;
  for (char c : instance) {
    if (!is_alnum(c) && c != '_' && c != '-')
      return false;
  }
  return true;
}

std::string shared_channel_endpoint(std::string_view channel, std::string_view instance) {
  if (!valid_channel_name(channel) || (!instance.empty() && !valid_share_instance(instance)))
    return {};
  std::string endpoint(kSharedChannelPrefix);
  endpoint += channel;
  if (!instance.empty()) {
    endpoint += '.';
    endpoint += instance;
  }
  return endpoint;  // at most 18 + 31 + 1 + 64 characters: always a valid shm name
}

bool share_channels(ChannelPlacement& placement, std::string_view instance, std::string& error) {
  if (!instance.empty() && !valid_share_instance(instance)) {
    error = "shared channels: instance " + quoted(std::string(instance)) + " must be 1.." +
            std::to_string(kMaxShareInstanceLength) + " characters of [A-Za-z0-9_-]";
    return false;
  }
  std::vector<std::string> endpoints(placement.channels.size());
  for (std::size_t i = 0; i < placement.channels.size(); ++i) {
    const ChannelSpec& spec = placement.channels[i];
    if (spec.storage == ChannelStorage::kUdp)
      continue;
    endpoints[i] = shared_channel_endpoint(spec.name, instance);
    if (endpoints[i].empty()) {
      error = placement.source_file + ":" + std::to_string(spec.line) + ": channel " +
              quoted(spec.name) + ": cannot be shared: a shared channel's name must be 1.." +
              std::to_string(kMaxChannelNameLength) + " characters of [a-z0-9_.]";
      return false;
    }
  }
  for (std::size_t i = 0; i < placement.channels.size(); ++i) {
    if (endpoints[i].empty())
      continue;
    placement.channels[i].storage = ChannelStorage::kShm;
    placement.channels[i].endpoint = std::move(endpoints[i]);
  }
  return true;
}

bool load_channel_placement(const std::string& path, std::span<const MessageTypeInfo> types,
                            ChannelPlacement& out, ConfigError& error) {
  ConfigDocument document;
  if (!document.load_file(path, error))
    return false;
  return read_placement(document, types, out, error);
}

bool parse_channel_placement(std::string_view text, const std::string& source_name,
                             std::span<const MessageTypeInfo> types, ChannelPlacement& out,
                             ConfigError& error) {
  ConfigDocument document;
  if (!document.parse(text, source_name, error))
    return false;
  return read_placement(document, types, out, error);
}

}  // namespace traverse::rcs
