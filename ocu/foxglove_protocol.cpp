#include "ocu/foxglove_protocol.hpp"

#include <cstring>
#include <limits>
#include <nlohmann/json.hpp>

namespace traverse::ocu {
namespace {

using Json = nlohmann::json;

// Invalid UTF-8 in a string (a topic or message from a client) is replaced, never thrown on.
std::string dump(const Json& j) {
  return j.dump(-1, ' ', false, Json::error_handler_t::replace);
}

bool read_u32(const Json& object, const char* key, std::uint32_t& out) {
  const auto it = object.find(key);
  if (it == object.end() || !it->is_number_integer())
    return false;
  if (it->is_number_unsigned()) {
    const auto v = it->get<std::uint64_t>();
    if (v > std::numeric_limits<std::uint32_t>::max())
      return false;
    out = static_cast<std::uint32_t>(v);
    return true;
  }
  const auto v = it->get<std::int64_t>();
  if (v < 0 || v > static_cast<std::int64_t>(std::numeric_limits<std::uint32_t>::max()))
    return false;
  out = static_cast<std::uint32_t>(v);
  return true;
}

bool read_string(const Json& object, const char* key, std::string& out) {
  const auto it = object.find(key);
  if (it == object.end() || !it->is_string())
    return false;
  out = it->get<std::string>();
  return true;
}

ClientRequest malformed(ClientRequest r, std::string why) {
  r.op = ClientOp::kMalformed;
  r.error = std::move(why);
  return r;
}

void store_le32(char* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i)
    p[i] = static_cast<char>((v >> (8 * i)) & 0xFFu);
}

void store_le64(char* p, std::uint64_t v) {
  for (int i = 0; i < 8; ++i)
    p[i] = static_cast<char>((v >> (8 * i)) & 0xFFu);
}

}  // namespace

std::string server_info_json(const ServerInfo& info) {
  Json j = {{"op", "serverInfo"},
            {"name", info.name},
            {"capabilities", info.capabilities},
            {"supportedEncodings", info.supported_encodings},
            {"sessionId", info.session_id}};
  Json metadata = Json::object();
  for (const auto& [key, value] : info.metadata)
    metadata[key] = value;
  j["metadata"] = metadata;
  return dump(j);
}

std::string status_json(StatusLevel level, std::string_view message) {
  return dump(Json{{"op", "status"}, {"level", static_cast<int>(level)}, {"message", message}});
}

std::string advertise_json(std::span<const ChannelAdvert> channels) {
  Json list = Json::array();
  for (const ChannelAdvert& c : channels) {
    list.push_back(Json{{"id", c.id},
                        {"topic", c.topic},
                        {"encoding", c.encoding},
                        {"schemaName", c.schema_name},
                        {"schema", c.schema},
                        {"schemaEncoding", c.schema_encoding}});
  }
  return dump(Json{{"op", "advertise"}, {"channels", list}});
}

std::string unadvertise_json(std::span<const std::uint32_t> channel_ids) {
  return dump(
      Json{{"op", "unadvertise"},
           {"channelIds", std::vector<std::uint32_t>(channel_ids.begin(), channel_ids.end())}});
}

std::string parameter_values_json(std::span<const ParameterValue> parameters,
                                  const std::optional<std::string>& id) {
  Json list = Json::array();
  for (const ParameterValue& p : parameters) {
    Json value = Json::parse(p.value_json, nullptr, /*allow_exceptions=*/false);
    if (value.is_discarded())
      value = p.value_json;  // not JSON after all: pass the text as a string
    list.push_back(Json{{"name", p.name}, {"value", value}});
  }
  Json j = {{"op", "parameterValues"}, {"parameters", list}};
  if (id)
    j["id"] = *id;
  return dump(j);
}

void write_message_data_header(char* out, std::uint32_t subscription_id,
                               std::uint64_t timestamp_ns) {
  out[0] = static_cast<char>(kOpMessageData);
  store_le32(out + 1, subscription_id);
  store_le64(out + 5, timestamp_ns);
}

std::string message_data_frame(std::uint32_t subscription_id, std::uint64_t timestamp_ns,
                               std::string_view payload) {
  std::string frame(kMessageDataHeaderSize + payload.size(), '\0');
  write_message_data_header(frame.data(), subscription_id, timestamp_ns);
  std::memcpy(frame.data() + kMessageDataHeaderSize, payload.data(), payload.size());
  return frame;
}

ClientRequest parse_client_text(std::string_view text) {
  ClientRequest r;
  const Json j = Json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded())
    return malformed(std::move(r), "not JSON");
  if (!j.is_object())
    return malformed(std::move(r), "not a JSON object");
  if (!read_string(j, "op", r.op_name))
    return malformed(std::move(r), "no \"op\" string");
  const std::string& op = r.op_name;

  if (op == "subscribe") {
    const auto it = j.find("subscriptions");
    if (it == j.end() || !it->is_array())
      return malformed(std::move(r), "subscribe: no \"subscriptions\" array");
    for (const Json& s : *it) {
      Subscription sub;
      if (!s.is_object() || !read_u32(s, "id", sub.id) || !read_u32(s, "channelId", sub.channel_id))
        return malformed(std::move(r), "subscribe: each subscription needs id and channelId");
      r.subscriptions.push_back(sub);
    }
    r.op = ClientOp::kSubscribe;
    return r;
  }
  if (op == "unsubscribe" || op == "unadvertise") {
    const char* key = op == "unsubscribe" ? "subscriptionIds" : "channelIds";
    const auto it = j.find(key);
    if (it == j.end() || !it->is_array())
      return malformed(std::move(r), op + ": no \"" + key + "\" array");
    for (const Json& v : *it) {
      Json holder = {{"v", v}};
      std::uint32_t id = 0;
      if (!read_u32(holder, "v", id))
        return malformed(std::move(r), op + ": ids are integers 0..2^32-1");
      r.ids.push_back(id);
    }
    r.op = op == "unsubscribe" ? ClientOp::kUnsubscribe : ClientOp::kUnadvertise;
    return r;
  }
  if (op == "advertise") {
    const auto it = j.find("channels");
    if (it == j.end() || !it->is_array())
      return malformed(std::move(r), "advertise: no \"channels\" array");
    for (const Json& c : *it) {
      ClientChannel channel;
      if (!c.is_object() || !read_u32(c, "id", channel.id) ||
          !read_string(c, "topic", channel.topic) || !read_string(c, "encoding", channel.encoding))
        return malformed(std::move(r), "advertise: each channel needs id, topic and encoding");
      read_string(c, "schemaName", channel.schema_name);
      r.channels.push_back(std::move(channel));
    }
    r.op = ClientOp::kAdvertise;
    return r;
  }
  if (op == "getParameters" || op == "setParameters" || op == "subscribeParameterUpdates" ||
      op == "unsubscribeParameterUpdates") {
    if (j.contains("id")) {
      std::string id;
      if (!read_string(j, "id", id))
        return malformed(std::move(r), op + ": \"id\" must be a string");
      r.request_id = id;
    }
    if (op == "setParameters") {
      const auto it = j.find("parameters");
      if (it == j.end() || !it->is_array())
        return malformed(std::move(r), "setParameters: no \"parameters\" array");
      for (const Json& p : *it) {
        std::string name;
        if (!p.is_object() || !read_string(p, "name", name))
          return malformed(std::move(r), "setParameters: each parameter needs a name");
        r.parameter_names.push_back(name);
      }
      r.op = ClientOp::kSetParameters;
      return r;
    }
    const auto it = j.find("parameterNames");
    if (it != j.end()) {
      if (!it->is_array())
        return malformed(std::move(r), op + ": \"parameterNames\" must be an array");
      for (const Json& n : *it) {
        if (!n.is_string())
          return malformed(std::move(r), op + ": parameter names are strings");
        r.parameter_names.push_back(n.get<std::string>());
      }
    }
    r.op = op == "getParameters"               ? ClientOp::kGetParameters
           : op == "subscribeParameterUpdates" ? ClientOp::kSubscribeParameterUpdates
                                               : ClientOp::kUnsubscribeParameterUpdates;
    return r;
  }
  r.op = ClientOp::kUnknown;
  return r;
}

ClientPublish parse_client_binary(std::span<const std::byte> message) {
  ClientPublish p;
  if (message.empty()) {
    p.error = "empty binary message";
    return p;
  }
  const auto opcode = std::to_integer<std::uint8_t>(message[0]);
  if (opcode != kOpClientPublish) {
    p.error = "binary opcode " + std::to_string(opcode) + " is not supported (only 1, publish)";
    return p;
  }
  if (message.size() < 5) {
    p.error = "client publish shorter than its 5-byte header";
    return p;
  }
  std::uint32_t id = 0;
  for (int i = 0; i < 4; ++i)
    id |= std::to_integer<std::uint32_t>(message[1 + static_cast<std::size_t>(i)]) << (8 * i);
  p.ok = true;
  p.channel_id = id;
  p.payload = message.subspan(5);
  return p;
}

}  // namespace traverse::ocu
