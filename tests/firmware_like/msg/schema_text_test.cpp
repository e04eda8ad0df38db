// Schemas generated from the field metadata, against texts written out by hand.
#include "firmware_like/msg/schema_text.hpp"

#include <gtest/gtest.h>

#include <string>

#include "firmware_like/msg/kernel_message_fields.hpp"
#include "firmware_like/msg/map_messages.hpp"
#include "firmware_like/msg/plan_messages.hpp"

namespace traverse::msg {
namespace {

TEST(SchemaText, CompactSchemaOfNodeCommand) {
  EXPECT_EQ(compact_schema<rcs::NodeCommand>(),
            "struct NodeCommand 24\n"
            "  0 u32 serial: command serial number, 0 before the first command\n"
            "  4 u16 verb (enum): CommandVerb: 1 init, 2 start, 3 stop, 100 and up module verbs "
            "(command_verbs.hpp)\n"
            "  6 u16 reserved: zero\n"
            "  8 i32[4] args: verb arguments (kSetGoal: easting cm, northing cm, UTM zone, 1 "
            "north)\n");
}

TEST(SchemaText, JsonSchemaOfWaypoint) {
  EXPECT_EQ(json_schema<Waypoint>(),
            R"({"title":"Waypoint","type":"object","properties":{)"
            R"("x_m":{"type":"number","description":"local (odometry) frame [m]"},)"
            R"("y_m":{"type":"number","description":"local (odometry) frame [m]"}}})");
}

TEST(SchemaText, NestedStructIsWrittenOnceAfterItsUser) {
  const std::string text = compact_schema<CostCellBatch>();
  const std::size_t batch = text.find("struct CostCellBatch 32792\n");
  const std::size_t use = text.find("  24 CostCell[2048] cells: the cost cells\n");
  const std::size_t cell = text.find("struct CostCell 16\n");
  EXPECT_EQ(batch, 0u);
  ASSERT_NE(use, std::string::npos);
  ASSERT_NE(cell, std::string::npos);
  EXPECT_LT(use, cell);
  EXPECT_EQ(text.find("struct CostCell 16\n", cell + 1), std::string::npos);
  EXPECT_NE(text.find("  15 u8 reserved: zero\n", cell), std::string::npos);
}

TEST(SchemaText, JsonSchemaOfArraysStringsAndNestedStructs) {
  const std::string status = json_schema<rcs::NodeStatus>();
  EXPECT_NE(status.find(R"("name":{"type":"string","maxLength":23,"description":"node name"})"),
            std::string::npos);
  EXPECT_NE(status.find(R"("module":{"type":"array","minItems":64,"maxItems":64,)"
                        R"("items":{"type":"integer"},)"),
            std::string::npos);
  const std::string list = json_schema<WaypointList>();
  EXPECT_NE(list.find(R"("points":{"type":"array","minItems":512,"maxItems":512,)"
                      R"("items":{"type":"object","title":"Waypoint","properties":{"x_m":)"),
            std::string::npos);
  EXPECT_EQ(list.back(), '}');
}

}  // namespace
}  // namespace traverse::msg
