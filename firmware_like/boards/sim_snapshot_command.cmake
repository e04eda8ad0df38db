# `traverse sim snapshot` (docs/simulator.md "Snapshots"): a course's camera images, ground truth,
# calibrations and overhead true cost at one moment. Host only: sim/ is not built for the boards.
if(NOT CMAKE_CROSSCOMPILING)
  find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
  find_package(ZLIB REQUIRED)
  traverse_add_library(traverse_sim_snapshot_command
                       SOURCES ${CMAKE_CURRENT_LIST_DIR}/sim_snapshot_command.cpp
                       LIBS traverse_stereo_command)
  target_link_libraries(traverse_sim_snapshot_command PRIVATE traverse_sim_camera
                        traverse_sim_course traverse_sim_vehicle traverse_sim_world opencv_core
                        opencv_imgproc opencv_imgcodecs ZLIB::ZLIB)
  # So `--course smoke` finds config/courses/smoke.toml from a build folder too.
  target_compile_definitions(traverse_sim_snapshot_command
                             PRIVATE TRAVERSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
