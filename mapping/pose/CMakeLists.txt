# POSE (DESIGN.md sections 1, 5 and 6; paper section 4): the estimators of mapping/pose_estimation
# bound to VehicleStatus, the IMU and GPS serial streams, and the LocalPose / GlobalPose channels
# at 50 Hz.
traverse_add_library(traverse_pose_node SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/pose_node.cpp
                     LIBS traverse_pose traverse_imu traverse_nmea traverse_msg traverse_rcs_node
                          traverse_rcs_wire)
