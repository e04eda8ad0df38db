// The Foxglove WebSocket protocol, subprotocol "foxglove.websocket.v1" (Foxglove's ws-protocol
// spec, docs/spec.md of foxglove/ws-protocol), as the operator station speaks it (DESIGN.md
// section 9; paper section 6: the OCU's live view): the server's JSON messages (serverInfo,
// status, advertise, unadvertise, parameterValues) and binary message data, and the parsing of
// what a client sends (subscribe, unsubscribe, advertise, unadvertise, getParameters,
// setParameters, binary clientPublish). Pure functions over strings and bytes, so the framing is
// tested without a socket (tests/ocu). Host code: it allocates; malformed input is an error
// value, never an exception.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace traverse::ocu {

inline constexpr const char* kFoxgloveSubprotocol = "foxglove.websocket.v1";
// The encoding of operator command datagrams a client publishes (contract section 6).
inline constexpr const char* kWireEncoding = "traverse.wire";

// Binary opcodes. The server's and the client's tables overlap (both start at 0x01).
inline constexpr std::uint8_t kOpMessageData = 0x01;    // server -> client
inline constexpr std::uint8_t kOpTime = 0x02;           // server -> client
inline constexpr std::uint8_t kOpClientPublish = 0x01;  // client -> server

enum class StatusLevel : int { kInfo = 0, kWarning = 1, kError = 2 };

// A server channel as advertised.
struct ChannelAdvert {
  std::uint32_t id = 0;
  std::string topic;
  std::string encoding;  // "json"
  std::string schema_name;
  std::string schema;           // the JSON Schema text
  std::string schema_encoding;  // "jsonschema"
};

struct ServerInfo {
  std::string name;
  std::vector<std::string> capabilities;
  std::vector<std::string> supported_encodings;
  std::vector<std::pair<std::string, std::string>> metadata;
  std::string session_id;
};

// A parameter as parameterValues carries it: `value_json` is the value's JSON text (a number,
// bool, string or array), so parameters of every TOML type pass through unchanged.
struct ParameterValue {
  std::string name;
  std::string value_json;
};

std::string server_info_json(const ServerInfo& info);
std::string status_json(StatusLevel level, std::string_view message);
std::string advertise_json(std::span<const ChannelAdvert> channels);
std::string unadvertise_json(std::span<const std::uint32_t> channel_ids);
// `id` is the request's id, echoed when it had one.
std::string parameter_values_json(std::span<const ParameterValue> parameters,
                                  const std::optional<std::string>& id);

// Message data: opcode 0x01, subscription id (u32 LE), receive timestamp (u64 LE nanoseconds),
// then the payload.
inline constexpr std::size_t kMessageDataHeaderSize = 1 + 4 + 8;
std::string message_data_frame(std::uint32_t subscription_id, std::uint64_t timestamp_ns,
                               std::string_view payload);
// Writes only the 13-byte header, for a payload the caller appends (no copy of large payloads).
void write_message_data_header(char* out, std::uint32_t subscription_id,
                               std::uint64_t timestamp_ns);

// What a client's text message asks for.
enum class ClientOp : std::uint8_t {
  kSubscribe,
  kUnsubscribe,
  kAdvertise,
  kUnadvertise,
  kGetParameters,
  kSetParameters,
  kSubscribeParameterUpdates,
  kUnsubscribeParameterUpdates,
  kUnknown,  // a well-formed message with an op this server does not implement
  kMalformed,
};

struct Subscription {
  std::uint32_t id = 0;
  std::uint32_t channel_id = 0;
};

struct ClientChannel {
  std::uint32_t id = 0;
  std::string topic;
  std::string encoding;
  std::string schema_name;
};

struct ClientRequest {
  ClientOp op = ClientOp::kMalformed;
  std::string op_name;                       // as sent, for status messages
  std::string error;                         // kMalformed: what was wrong
  std::vector<Subscription> subscriptions;   // kSubscribe
  std::vector<std::uint32_t> ids;            // kUnsubscribe (subscription ids), kUnadvertise
  std::vector<ClientChannel> channels;       // kAdvertise
  std::vector<std::string> parameter_names;  // kGetParameters, kSetParameters
  std::optional<std::string> request_id;     // kGetParameters, kSetParameters
};

// Parses one text message. Ids must be integers in 0..2^32-1; fields missing or of the wrong
// type make the request kMalformed with the reason.
ClientRequest parse_client_text(std::string_view text);

// A client's binary message: opcode 0x01 (clientPublish), client channel id, payload.
struct ClientPublish {
  bool ok = false;
  std::string error;
  std::uint32_t channel_id = 0;
  std::span<const std::byte> payload;  // points into the message
};
ClientPublish parse_client_binary(std::span<const std::byte> message);

}  // namespace traverse::ocu
