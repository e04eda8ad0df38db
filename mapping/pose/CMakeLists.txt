# POSE (DESIGN.md sections 1 and 6; paper section 4): UTM conversion, the local (odometry) and
# global (UTM) pose estimators, and their config loader. Plain classes; a node binds them later.
find_package(Eigen3 REQUIRED NO_MODULE)
traverse_add_library(traverse_pose
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/utm.cpp ${CMAKE_CURRENT_SOURCE_DIR}/local_pose_estimator.cpp
          ${CMAKE_CURRENT_SOURCE_DIR}/global_pose_estimator.cpp
          ${CMAKE_CURRENT_SOURCE_DIR}/pose_config.cpp
  LIBS traverse::geographiclib Eigen3::Eigen traverse_rcs_config)
# The POSE node (DESIGN.md sections 1, 5 and 6): the estimators bound to VehicleStatus, the IMU
# and GPS serial streams, and the LocalPose / GlobalPose channels at 50 Hz.
traverse_add_library(traverse_pose_node SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/pose_node.cpp
                     LIBS traverse_pose traverse_imu traverse_nmea traverse_msg traverse_rcs_node
                          traverse_rcs_wire)
