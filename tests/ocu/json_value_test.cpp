// The field-by-field JSON value encoder (firmware_like/msg/json_value.hpp) on known messages,
// and against the JSON Schema the same field table gives, for every type the station shows.
#include "firmware_like/msg/json_value.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <nlohmann/json.hpp>

#include "firmware_like/msg/catalog.hpp"
#include "firmware_like/msg/kernel_message_fields.hpp"
#include "firmware_like/msg/schema_text.hpp"
#include "ocu/message_catalog.hpp"

namespace traverse::msg {

// A small struct with every kind of field, described like the catalog's.
struct TestInner {
  std::int16_t a = 0;
  bool b = false;
};
template <>
struct MessageFields<TestInner> {
  static constexpr const char* kName = "TestInner";
  static constexpr FieldInfo kFields[] = {
      TRAVERSE_MSG_FIELD(TestInner, a, "", "a"),
      TRAVERSE_MSG_FIELD(TestInner, b, "", "b"),
  };
};
static_assert(layout_complete<TestInner>());

struct TestOuter {
  std::uint64_t big = 0;
  TestInner items[2] = {};
  char label[8] = {};
  std::int8_t small = 0;
  std::uint8_t grid[2][3] = {};
  float ratio = 0.0f;
};
template <>
struct MessageFields<TestOuter> {
  static constexpr const char* kName = "TestOuter";
  static constexpr FieldInfo kFields[] = {
      TRAVERSE_MSG_FIELD(TestOuter, big, "", "u64"),
      TRAVERSE_MSG_FIELD(TestOuter, items, "", "nested"),
      TRAVERSE_MSG_FIELD(TestOuter, label, "", "text"),
      TRAVERSE_MSG_FIELD(TestOuter, small, "", "i8"),
      TRAVERSE_MSG_FIELD(TestOuter, grid, "", "2-D"),
      TRAVERSE_MSG_FIELD(TestOuter, ratio, "", "f32"),
  };
};
static_assert(layout_complete<TestOuter>());

namespace {

TEST(JsonValue, DriveCommandFieldByField) {
  DriveCommand c;
  c.stamp_ns = -123;
  c.sequence = 7;
  c.speed_mps = 1.5;
  c.turn_rate_rad_s = -0.25;
  c.mode = DriveMode::kVelocity;
  EXPECT_EQ(json_value(c),
            R"({"stamp_ns":-123,"sequence":7,"speed_mps":1.5,"turn_rate_rad_s":-0.25,"mode":1,)"
            R"("reserved":[0,0,0,0,0,0,0]})");
}

TEST(JsonValue, NestedArraysStringsBoolsAndExactIntegers) {
  TestOuter o;
  o.big = std::numeric_limits<std::uint64_t>::max();
  o.items[0] = {-32768, true};
  o.items[1] = {5, false};
  std::memcpy(o.label, "a\"b\\c\n", 7);
  o.small = -1;
  o.grid[1][2] = 9;
  o.ratio = 0.1f;
  EXPECT_EQ(json_value(o),
            R"({"big":18446744073709551615,"items":[{"a":-32768,"b":true},{"a":5,"b":false}],)"
            R"("label":"a\"b\\c\u000a","small":-1,"grid":[0,0,0,0,0,9],"ratio":0.1})");
}

TEST(JsonValue, NonFiniteFloatsAreNullAndUnterminatedStringsStopAtTheirLimit) {
  TestOuter o;
  o.ratio = std::numeric_limits<float>::quiet_NaN();
  std::memset(o.label, 'x', sizeof(o.label));  // no terminator: 7 characters, as maxLength says
  const std::string text = json_value(o);
  EXPECT_NE(text.find(R"("label":"xxxxxxx","small")"), std::string::npos) << text;
  EXPECT_NE(text.find(R"("ratio":null})"), std::string::npos) << text;
  o.ratio = -std::numeric_limits<float>::infinity();
  EXPECT_NE(json_value(o).find(R"("ratio":null})"), std::string::npos);
}

TEST(JsonValue, BytesAboveAsciiAreEscapedSoTheTextIsValidJson) {
  rcs::NodeStatus s;
  s.name[0] = static_cast<char>(0xC3);
  s.name[1] = static_cast<char>(0x28);  // not UTF-8
  const std::string text = json_value(s);
  EXPECT_NE(text.find(R"("name":"\u00c3(")"), std::string::npos);
  EXPECT_FALSE(nlohmann::json::parse(text, nullptr, false).is_discarded());
}

TEST(JsonValue, TooFewBytesGiveNothing) {
  DriveCommand c;
  const auto bytes = std::as_bytes(std::span<const DriveCommand, 1>(&c, 1));
  std::string out = "keep";
  EXPECT_FALSE(append_json_value(out, fields<DriveCommand>(), bytes.first(sizeof(c) - 1)));
  EXPECT_EQ(out, "keep");
  EXPECT_EQ(json_value(fields<DriveCommand>(), bytes.first(10)), "");
}

// Every property the schema lists is in the value with the schema's JSON type, recursively.
void expect_matches(const nlohmann::json& value, const nlohmann::json& schema,
                    const std::string& at) {
  const std::string type = schema["type"];
  if (type == "object") {
    ASSERT_TRUE(value.is_object()) << at;
    ASSERT_EQ(value.size(), schema["properties"].size()) << at;
    for (const auto& [key, sub] : schema["properties"].items()) {
      ASSERT_TRUE(value.contains(key)) << at << "." << key;
      expect_matches(value[key], sub, at + "." + key);
    }
  } else if (type == "array") {
    ASSERT_TRUE(value.is_array()) << at;
    EXPECT_EQ(value.size(), schema["minItems"].get<std::size_t>()) << at;
    if (!value.empty())
      expect_matches(value[0], schema["items"], at + "[0]");
  } else if (type == "integer") {
    EXPECT_TRUE(value.is_number_integer()) << at;
  } else if (type == "number") {
    EXPECT_TRUE(value.is_number()) << at;
  } else if (type == "boolean") {
    EXPECT_TRUE(value.is_boolean()) << at;
  } else if (type == "string") {
    EXPECT_TRUE(value.is_string()) << at;
  }
}

TEST(JsonValue, EveryShownTypeMatchesItsOwnSchema) {
  for (const ocu::DescribedType& t : ocu::described_types()) {
    std::vector<std::byte> zeros(t.size);
    const std::string text = json_value(t.fields, zeros);
    const nlohmann::json value = nlohmann::json::parse(text, nullptr, false);
    ASSERT_FALSE(value.is_discarded()) << t.type_name;
    expect_matches(value, nlohmann::json::parse(json_schema(t.schema_name, t.fields)), t.type_name);
  }
  EXPECT_GE(ocu::described_types().size(), 15u);
}

}  // namespace
}  // namespace traverse::msg
