# Tests of pose estimation (DESIGN.md section 6; paper section 4): UTM against GeoConvert's answers,
# the estimators on synthetic trajectories with known truth, and the config loader.
traverse_add_test(utm_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/utm_test.cpp
                  LIBS traverse_pose LABELS mapping TIMEOUT 120)
target_compile_definitions(utm_test PRIVATE TRAVERSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
traverse_add_test(pose_estimator_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/pose_estimator_test.cpp
                  LIBS traverse_pose LABELS mapping TIMEOUT 120)
traverse_add_test(pose_config_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/pose_config_test.cpp
                  LIBS traverse_pose LABELS mapping TIMEOUT 120)
target_compile_definitions(pose_config_test PRIVATE TRAVERSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
