// The module verbs keep the numbers they had before they were one list (they are on the wire and
// in traces), are unique, have names, and a goal survives the trip through a command.
#include "firmware_like/msg/command_verbs.hpp"

#include <gtest/gtest.h>

#include <string_view>

namespace traverse::msg {
namespace {

std::uint16_t number(rcs::CommandVerb verb) {
  return static_cast<std::uint16_t>(verb);
}

TEST(CommandVerbs, NumbersAreTheOnesOnTheWire) {
  EXPECT_EQ(number(kSaveMap), 100);
  EXPECT_EQ(number(kClearMap), 101);
  EXPECT_EQ(number(kSetGoal), 110);
  EXPECT_EQ(number(kSaveRoute), 111);
  EXPECT_EQ(number(kUseLocalPose), 112);
  EXPECT_EQ(number(kUseGlobalPose), 113);
  EXPECT_EQ(std::size(kModuleVerbs), 6u);
}

TEST(CommandVerbs, EveryVerbHasItsNameAndUnknownNumbersHaveNone) {
  EXPECT_EQ(std::string_view(module_verb_name(kClearMap)), "clear_map");
  EXPECT_EQ(std::string_view(module_verb_name(kUseGlobalPose)), "use_global_pose");
  EXPECT_EQ(module_verb_name(module_verb(2)), nullptr);
  EXPECT_EQ(module_verb_name(rcs::CommandVerb::kStart), nullptr);
}

TEST(CommandVerbs, ErrorCodesKeepTheirNumbers) {
  EXPECT_EQ(static_cast<std::uint32_t>(WmError::kNotSupported), 4u);
  EXPECT_EQ(static_cast<std::uint32_t>(PlannerError::kRouteFull), 4u);
  EXPECT_EQ(static_cast<std::uint32_t>(PlannerError::kNotSupported), 6u);
}

TEST(CommandVerbs, GoalTravelsInCentimetres) {
  const rcs::NodeCommand c = make_goal_command(7, GoalArgs{585000.254, 4500000.756, 17, false});
  EXPECT_EQ(c.serial, 7u);
  EXPECT_EQ(c.verb, kSetGoal);
  EXPECT_EQ(c.args[0], 58500025);
  EXPECT_EQ(c.args[1], 450000076);
  const GoalArgs g = goal_of(c);
  EXPECT_DOUBLE_EQ(g.easting_m, 585000.25);
  EXPECT_DOUBLE_EQ(g.northing_m, 4500000.76);
  EXPECT_EQ(g.utm_zone, 17);
  EXPECT_FALSE(g.north);
}

}  // namespace
}  // namespace traverse::msg
