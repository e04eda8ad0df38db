# `traverse run` (docs/main-job.md): the controller board and the simulator rig in lockstep, with
# reports and pictures. Host builds only: the simulator and the PNG pictures (OpenCV).
if(NOT CMAKE_CROSSCOMPILING)
  find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
  traverse_add_library(traverse_closed_loop
    SOURCES ${CMAKE_CURRENT_LIST_DIR}/closed_loop.cpp ${CMAKE_CURRENT_LIST_DIR}/run_report.cpp
            ${CMAKE_CURRENT_LIST_DIR}/run_pictures.cpp ${CMAKE_CURRENT_LIST_DIR}/course_floor.cpp
    LIBS traverse_controller_board traverse_sim_rig traverse_allocation_counter traverse_astar)
  target_link_libraries(traverse_closed_loop PRIVATE opencv_core opencv_imgproc opencv_imgcodecs)
  traverse_add_library(traverse_run_command SOURCES ${CMAKE_CURRENT_LIST_DIR}/run_command.cpp
                       LIBS traverse_closed_loop)
endif()
