// The capacities keep the values they had where they were defined before (they size messages on
// the wire and saved files), and the messages are sized by them.
#include "firmware_like/msg/capacities.hpp"

#include <gtest/gtest.h>

#include "firmware_like/msg/catalog.hpp"

namespace traverse::msg {
namespace {

TEST(Capacities, ValuesAreTheOnesTheMessagesAndPoolsWereBuiltWith) {
  EXPECT_EQ(kCostCellBatchCapacity, 2048u);
  EXPECT_EQ(kLabelledPointCapacity, 16384u);
  EXPECT_EQ(kWaypointCapacity, 512u);
  EXPECT_EQ(kLocalGridSize, 200);
  EXPECT_EQ(kPlannerGridSize, 201);
  EXPECT_EQ(kMapLayerCount, 6);
  EXPECT_EQ(kMaxGroundModels, 8);
  EXPECT_EQ(kMaxPriorModels, 4);
  EXPECT_EQ(kMaxTerrainModels, 32);
  EXPECT_EQ(kMaxTrajectories, 96u);
  EXPECT_EQ(kPosesPerTrajectory, 16u);
  EXPECT_EQ(kMaxFootprintSamples, 128u);
  EXPECT_EQ(kMaxWaypoints, 512u);
  EXPECT_EQ(kRouteCapacity, 4096u);
  EXPECT_EQ(kMaxBatchInputs, 8);
}

TEST(Capacities, MessagesAreSizedByThem) {
  EXPECT_EQ(sizeof(CostCellBatch{}.cells) / sizeof(CostCell), kCostCellBatchCapacity);
  EXPECT_EQ(sizeof(LabelledPoints{}.points) / sizeof(LabelledPoint), kLabelledPointCapacity);
  EXPECT_EQ(sizeof(WaypointList{}.points) / sizeof(Waypoint), kWaypointCapacity);
  EXPECT_EQ(sizeof(PlannerGrid{}.cells), 201u * 201u);
  EXPECT_EQ(sizeof(MapLayers{}.cells), 6u * 200u * 200u);
}

}  // namespace
}  // namespace traverse::msg
