// The Foxglove WebSocket framing (ocu/foxglove_protocol.hpp): binary message data byte by byte,
// the server's JSON messages, and what a client may send, malformed input included.
#include "ocu/foxglove_protocol.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

namespace traverse::ocu {
namespace {

using Json = nlohmann::json;

TEST(FoxgloveProtocol, MessageDataIsOpcodeSubscriptionTimestampPayload) {
  const std::string frame = message_data_frame(0x04030201u, 0x0807060504030201ull, "{}");
  const std::string expected("\x01\x01\x02\x03\x04\x01\x02\x03\x04\x05\x06\x07\x08{}", 15);
  EXPECT_EQ(frame, expected);
  EXPECT_EQ(kMessageDataHeaderSize, 13u);
}

TEST(FoxgloveProtocol, ServerInfoAdvertiseAndStatus) {
  ServerInfo info;
  info.name = "station";
  info.capabilities = {"clientPublish", "parameters"};
  info.supported_encodings = {kWireEncoding};
  info.metadata = {{"vehicle", "sim"}};
  info.session_id = "42";
  const Json s = Json::parse(server_info_json(info));
  EXPECT_EQ(s["op"], "serverInfo");
  EXPECT_EQ(s["capabilities"], Json({"clientPublish", "parameters"}));
  EXPECT_EQ(s["supportedEncodings"], Json({"traverse.wire"}));
  EXPECT_EQ(s["metadata"]["vehicle"], "sim");
  EXPECT_EQ(s["sessionId"], "42");

  const ChannelAdvert c{3, "/pose", "json", "foxglove.PoseInFrame", "{}", "jsonschema"};
  const Json a = Json::parse(advertise_json(std::span(&c, 1)));
  EXPECT_EQ(a, Json::parse(R"({"op":"advertise","channels":[{"id":3,"topic":"/pose",)"
                           R"("encoding":"json","schemaName":"foxglove.PoseInFrame",)"
                           R"("schema":"{}","schemaEncoding":"jsonschema"}]})"));
  const std::uint32_t ids[] = {1, 2};
  EXPECT_EQ(Json::parse(unadvertise_json(ids)),
            Json::parse(R"({"op":"unadvertise","channelIds":[1,2]})"));
  EXPECT_EQ(Json::parse(status_json(StatusLevel::kError, "no \"x\"")),
            Json::parse(R"({"op":"status","level":2,"message":"no \"x\""})"));
}

TEST(FoxgloveProtocol, ParameterValuesKeepTheirJsonTypesAndTheRequestId) {
  const ParameterValue p[] = {{"/planner/a", "1.5"}, {"/planner/b", "[1,2]"}, {"/s/c", "\"x\""}};
  const Json j = Json::parse(parameter_values_json(p, std::string("r1")));
  EXPECT_EQ(j["op"], "parameterValues");
  EXPECT_EQ(j["id"], "r1");
  EXPECT_EQ(j["parameters"][0]["value"], 1.5);
  EXPECT_EQ(j["parameters"][1]["value"], Json({1, 2}));
  EXPECT_EQ(j["parameters"][2]["value"], "x");
  EXPECT_FALSE(Json::parse(parameter_values_json(p, std::nullopt)).contains("id"));
}

TEST(FoxgloveProtocol, ParsesWhatAClientSends) {
  ClientRequest r = parse_client_text(
      R"({"op":"subscribe","subscriptions":[{"id":0,"channelId":3},{"id":7,"channelId":4294967295}]})");
  ASSERT_EQ(r.op, ClientOp::kSubscribe);
  ASSERT_EQ(r.subscriptions.size(), 2u);
  EXPECT_EQ(r.subscriptions[1].id, 7u);
  EXPECT_EQ(r.subscriptions[1].channel_id, 4294967295u);

  r = parse_client_text(R"({"op":"unsubscribe","subscriptionIds":[0,7]})");
  ASSERT_EQ(r.op, ClientOp::kUnsubscribe);
  EXPECT_EQ(r.ids, (std::vector<std::uint32_t>{0, 7}));

  r = parse_client_text(
      R"({"op":"advertise","channels":[{"id":1,"topic":"/traverse/operator_command",)"
      R"("encoding":"traverse.wire","schemaName":"x"}]})");
  ASSERT_EQ(r.op, ClientOp::kAdvertise);
  EXPECT_EQ(r.channels[0].topic, "/traverse/operator_command");
  EXPECT_EQ(r.channels[0].encoding, "traverse.wire");

  r = parse_client_text(R"({"op":"getParameters","parameterNames":["/a"],"id":"q"})");
  ASSERT_EQ(r.op, ClientOp::kGetParameters);
  EXPECT_EQ(r.parameter_names, std::vector<std::string>{"/a"});
  EXPECT_EQ(r.request_id, "q");

  r = parse_client_text(R"({"op":"setParameters","parameters":[{"name":"/a","value":2}]})");
  EXPECT_EQ(r.op, ClientOp::kSetParameters);
  EXPECT_EQ(parse_client_text(R"({"op":"fetchAsset","uri":"x","requestId":1})").op,
            ClientOp::kUnknown);
}

TEST(FoxgloveProtocol, MalformedRequestsSayWhy) {
  for (const char* text :
       {"", "[1]", "{\"op\":3}", R"({"op":"subscribe"})",
        R"({"op":"subscribe","subscriptions":[{"id":-1,"channelId":1}]})",
        R"({"op":"subscribe","subscriptions":[{"id":4294967296,"channelId":1}]})",
        R"({"op":"subscribe","subscriptions":[{"id":1.5,"channelId":1}]})",
        R"({"op":"unsubscribe","subscriptionIds":["a"]})",
        R"({"op":"advertise","channels":[{"id":1,"topic":"/x"}]})",
        R"({"op":"getParameters","parameterNames":[1]})",
        "{\"op\":\"subscribe\",\"subscriptions\":["}) {
    const ClientRequest r = parse_client_text(text);
    EXPECT_EQ(r.op, ClientOp::kMalformed) << text;
    EXPECT_FALSE(r.error.empty()) << text;
  }
}

TEST(FoxgloveProtocol, ClientPublishIsOpcodeChannelPayload) {
  const std::byte message[] = {std::byte{1}, std::byte{0x02}, std::byte{0x01}, std::byte{0},
                               std::byte{0}, std::byte{0xAA}, std::byte{0xBB}};
  const ClientPublish p = parse_client_binary(message);
  ASSERT_TRUE(p.ok);
  EXPECT_EQ(p.channel_id, 0x0102u);
  ASSERT_EQ(p.payload.size(), 2u);
  EXPECT_EQ(p.payload[0], std::byte{0xAA});

  EXPECT_FALSE(parse_client_binary({}).ok);
  EXPECT_FALSE(parse_client_binary(std::span(message, 4)).ok);  // header cut short
  const std::byte service_call[] = {std::byte{2}, std::byte{0}, std::byte{0}, std::byte{0},
                                    std::byte{0}};
  const ClientPublish refused = parse_client_binary(service_call);
  EXPECT_FALSE(refused.ok);
  EXPECT_NE(refused.error.find("opcode 2"), std::string::npos);
}

}  // namespace
}  // namespace traverse::ocu
