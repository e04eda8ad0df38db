# Tests of the POSE node (DESIGN.md sections 1, 5 and 6): the estimators bound to vehicle status,
# IMU and GPS streams in lockstep.
traverse_add_test(pose_node_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/pose_node_test.cpp
                  LIBS traverse_pose_node LABELS mapping TIMEOUT 120)
