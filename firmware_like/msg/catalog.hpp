// The message catalog: every application message type, by name and id, as config files and the
// wire know them. Ids from 103 (100..102 are the example demo board's, firmware_like/boards/demo);
// the kernel's own messages (1..99) are in firmware_like/rcs/kernel_messages.hpp. Add a type here
// when a module gains one.
#pragma once

#include "firmware_like/msg/map_messages.hpp"
#include "firmware_like/msg/operator_messages.hpp"
#include "firmware_like/msg/perception_messages.hpp"
#include "firmware_like/msg/plan_messages.hpp"
#include "firmware_like/msg/pose_messages.hpp"
#include "firmware_like/msg/timing_messages.hpp"
#include "firmware_like/msg/type_list.hpp"
#include "firmware_like/msg/vehicle_messages.hpp"

namespace traverse::msg {

using CatalogTypes = TypeList<DriveCommand, VehicleStatus, LocalPose, GlobalPose, PoseHistory,
                              CostCellBatch, LocalCostGrid, PlannerGrid, MapLayers, WaypointList,
                              LabelledPoints, ExecutiveTiming, CameraImage, MapSurface,
                              OperatorCommand, OperatorLinkStatus, OperatorState, CameraPair>;

}  // namespace traverse::msg
