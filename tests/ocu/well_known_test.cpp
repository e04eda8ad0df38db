// Traverse's messages as Foxglove's well-known schemas (ocu/well_known.hpp): a known grid in,
// the known base64 and fields layout out; poses, transforms, images and logs; each schema parses
// and names every field its values have.
#include "ocu/well_known.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

namespace traverse::ocu {
namespace {

using Json = nlohmann::json;

std::span<const std::uint8_t> text_bytes(std::string_view s) {
  return {reinterpret_cast<const std::uint8_t*>(s.data()), s.size()};
}

TEST(WellKnown, Base64OfRfc4648Vectors) {
  EXPECT_EQ(base64(text_bytes("")), "");
  EXPECT_EQ(base64(text_bytes("f")), "Zg==");
  EXPECT_EQ(base64(text_bytes("fo")), "Zm8=");
  EXPECT_EQ(base64(text_bytes("foo")), "Zm9v");
  EXPECT_EQ(base64(text_bytes("foob")), "Zm9vYg==");
  EXPECT_EQ(base64(text_bytes("fooba")), "Zm9vYmE=");
  EXPECT_EQ(base64(text_bytes("foobar")), "Zm9vYmFy");
  const std::uint8_t high[] = {0xFF, 0xFE, 0x00};
  EXPECT_EQ(base64(high), "//4A");
}

TEST(WellKnown, AKnownGridGivesKnownBase64AndLayout) {
  // 3 columns x 2 rows, row 0 south: costs 0 1 2 / 250 254 255.
  const std::uint8_t cells[] = {0, 1, 2, 250, 254, 255};
  GridLayer g;
  g.stamp_ns = 12'000'000'345;
  g.frame_id = kFrameLocal;
  g.origin_x_m = -0.3;
  g.origin_y_m = 10.0;
  g.cell_size_m = 0.2;
  g.columns = 3;
  g.rows = 2;
  g.field_name = "cost";
  g.cells = std::as_bytes(std::span(cells));
  const Json j = Json::parse(grid_json(g));
  EXPECT_EQ(j["data"], "AAEC+v7/");
  EXPECT_EQ(j["column_count"], 3);
  EXPECT_EQ(j["row_stride"], 3);
  EXPECT_EQ(j["cell_stride"], 1);
  EXPECT_EQ(j["fields"], Json::parse(R"([{"name":"cost","offset":0,"type":1}])"));
  EXPECT_EQ(j["cell_size"], Json::parse(R"({"x":0.2,"y":0.2})"));
  EXPECT_EQ(j["pose"]["position"], Json::parse(R"({"x":-0.3,"y":10.0,"z":0.0})"));
  EXPECT_EQ(j["pose"]["orientation"], Json::parse(R"({"x":0.0,"y":0.0,"z":0.0,"w":1.0})"));
  EXPECT_EQ(j["timestamp"], Json::parse(R"({"sec":12,"nsec":345})"));
  EXPECT_EQ(j["frame_id"], "local");
}

TEST(WellKnown, WideCellsSetTheStrideAndAWrongSizeGivesNothing) {
  const std::int16_t elevation[] = {-100, 300};  // cm, little-endian on every target
  GridLayer g;
  g.columns = 2;
  g.rows = 1;
  g.cell_size_m = 0.6;
  g.field_name = "elevation_cm";
  g.type = NumericType::kInt16;
  g.cells = std::as_bytes(std::span(elevation));
  const Json j = Json::parse(grid_json(g));
  EXPECT_EQ(j["cell_stride"], 2);
  EXPECT_EQ(j["row_stride"], 4);
  EXPECT_EQ(j["fields"][0]["type"], 4);
  EXPECT_EQ(j["data"], "nP8sAQ==");  // 9C FF 2C 01
  g.rows = 2;
  EXPECT_EQ(grid_json(g), "");
}

TEST(WellKnown, PosesTransformsImagesAndLogs) {
  const Json pose = Json::parse(pose_in_frame_json(5, kFrameLocal, Pose2d{1.0, 2.0, M_PI / 2}));
  EXPECT_EQ(pose["frame_id"], "local");
  EXPECT_NEAR(pose["pose"]["orientation"]["z"].get<double>(), std::sqrt(0.5), 1e-12);
  EXPECT_NEAR(pose["pose"]["orientation"]["w"].get<double>(), std::sqrt(0.5), 1e-12);
  EXPECT_EQ(pose["pose"]["position"]["x"], 1.0);

  const Pose2d path[] = {{0, 0, 0}, {1, 0, 0}};
  const Json poses = Json::parse(poses_in_frame_json(-1, kFrameLocal, path));
  EXPECT_EQ(poses["poses"].size(), 2u);
  EXPECT_EQ(poses["timestamp"], Json::parse(R"({"sec":0,"nsec":0})"));  // before the epoch

  const Transform2d t[] = {{7, kFrameUtm, kFrameLocal, {500000.0, 4400000.0, 0.0}}};
  const Json tf = Json::parse(frame_transforms_json(t));
  EXPECT_EQ(tf["transforms"][0]["parent_frame_id"], "utm");
  EXPECT_EQ(tf["transforms"][0]["child_frame_id"], "local");
  EXPECT_EQ(tf["transforms"][0]["translation"]["x"], 500000.0);
  EXPECT_EQ(tf["transforms"][0]["rotation"]["w"], 1.0);

  const std::uint8_t jpeg[] = {0xFF, 0xD8, 0xFF};
  const Json image = Json::parse(compressed_image_json(1, "camera_left", "jpeg", jpeg));
  EXPECT_EQ(image["data"], "/9j/");
  EXPECT_EQ(image["format"], "jpeg");

  const Json log =
      Json::parse(log_json(3'000'000'000, LogLevel::kError, "wm1: exec -> error", "x"));
  EXPECT_EQ(log["level"], 4);
  EXPECT_EQ(log["message"], "wm1: exec -> error");
  EXPECT_EQ(log["timestamp"]["sec"], 3);
}

TEST(WellKnown, EverySchemaNamesTheFieldsItsValuesHave) {
  const std::uint8_t cell = 0;
  GridLayer g;
  g.columns = g.rows = 1;
  g.cells = std::as_bytes(std::span(&cell, 1));
  const Pose2d p{};
  const Transform2d t{};
  const std::pair<std::string, std::string> cases[] = {
      {grid_schema(), grid_json(g)},
      {compressed_image_schema(), compressed_image_json(0, "f", "jpeg", {})},
      {pose_in_frame_schema(), pose_in_frame_json(0, "f", p)},
      {poses_in_frame_schema(), poses_in_frame_json(0, "f", std::span(&p, 1))},
      {frame_transforms_schema(), frame_transforms_json(std::span(&t, 1))},
      {log_schema(), log_json(0, LogLevel::kInfo, "m", "n")},
  };
  for (const auto& [schema_text, value_text] : cases) {
    const Json schema = Json::parse(schema_text);
    const Json value = Json::parse(value_text);
    ASSERT_TRUE(schema["title"].get<std::string>().starts_with("foxglove.")) << schema_text;
    EXPECT_EQ(schema["properties"].size(), value.size()) << schema["title"];
    for (const auto& [key, v] : value.items())
      EXPECT_TRUE(schema["properties"].contains(key)) << schema["title"] << " " << key;
  }
}

}  // namespace
}  // namespace traverse::ocu
