# SP1 obstacle detection tests (docs/obstacles.md): synthetic point sets with known labels, cells
# and borders; OpenCV-free, so they run on every board.
traverse_add_test(obstacle_labeler_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/obstacle_labeler_test.cpp
                  LIBS traverse_obstacles LABELS perception TIMEOUT 60)
traverse_add_test(negative_obstacles_test
                  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/negative_obstacles_test.cpp
                  LIBS traverse_obstacles LABELS perception TIMEOUT 60)
traverse_add_test(obstacle_cost_cells_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/cost_cells_test.cpp
                  LIBS traverse_obstacles LABELS perception TIMEOUT 60)
traverse_add_test(obstacle_config_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/obstacle_config_test.cpp
                  LIBS traverse_obstacles LABELS perception TIMEOUT 60)
target_compile_definitions(obstacle_config_test PRIVATE TRAVERSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Rendered simulator frames through the matcher, reprojection and labeler (and, for negative
# obstacles, the cost cells and WM1's fusion): the simulator is host-only.
if(NOT CMAKE_CROSSCOMPILING)
  traverse_add_test(obstacle_sim_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/obstacle_sim_test.cpp
                    LIBS traverse_obstacles traverse_stereo_reprojection traverse_sim_camera
                    LABELS perception sim TIMEOUT 300)
  target_compile_definitions(obstacle_sim_test PRIVATE TRAVERSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  traverse_add_test(negative_sim_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/negative_sim_test.cpp
                    LIBS traverse_obstacles traverse_stereo_reprojection traverse_sim_camera
                         traverse_sim_world traverse_map_cells
                    LABELS perception sim TIMEOUT 300)
  target_compile_definitions(negative_sim_test PRIVATE TRAVERSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
