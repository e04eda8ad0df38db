# The lockstep runner (DESIGN.md section 8; docs/main-job.md): the controller board and the
# simulator rig in one process on a virtual clock, the run reports, pictures and the course floor,
# and `traverse run`. Host only, like the rest of sim/.
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
traverse_add_library(traverse_closed_loop
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/closed_loop.cpp ${CMAKE_CURRENT_SOURCE_DIR}/run_report.cpp
          ${CMAKE_CURRENT_SOURCE_DIR}/run_pictures.cpp ${CMAKE_CURRENT_SOURCE_DIR}/course_floor.cpp
  LIBS traverse_controller_board traverse_sim_rig traverse_sim_course_goal traverse_rectify
       traverse_sim_camera traverse_allocation_counter
       traverse_astar)
target_link_libraries(traverse_closed_loop PRIVATE opencv_core opencv_imgproc opencv_imgcodecs)
traverse_add_library(traverse_run_command SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/run_command.cpp
                     LIBS traverse_closed_loop)
# `traverse course generate` (docs/courses.md "Generated families"): a generated course, its floor
# checked before it is written.
traverse_add_library(traverse_course_generate
                     SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/course_generate.cpp
                     LIBS traverse_closed_loop)
# `traverse eval` (docs/learning-eval.md): generated courses of a family, learning and baseline,
# the family's ratios with 95% intervals.
traverse_add_library(traverse_eval_command
                     SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/eval_command.cpp
                             ${CMAKE_CURRENT_SOURCE_DIR}/eval_stats.cpp
                     LIBS traverse_run_command traverse_course_generate)
