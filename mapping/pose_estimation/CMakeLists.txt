# Pose estimation (DESIGN.md section 6; paper section 4): UTM conversion, the local (odometry) and
# global (UTM) pose estimators, frame transforms and their config loader. Plain classes; the POSE
# node (mapping/pose) binds them to channels and a rate.
find_package(Eigen3 REQUIRED NO_MODULE)
traverse_add_library(traverse_pose
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/utm.cpp ${CMAKE_CURRENT_SOURCE_DIR}/local_pose_estimator.cpp
          ${CMAKE_CURRENT_SOURCE_DIR}/global_pose_estimator.cpp
          ${CMAKE_CURRENT_SOURCE_DIR}/pose_config.cpp
  LIBS traverse::geographiclib Eigen3::Eigen traverse_rcs_config)
