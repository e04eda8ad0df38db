# Courses (DESIGN.md section 8; docs/courses.md): the course file loader with file:line:key errors,
# the local frame's place on Earth (GeographicLib), and the generated course families
# (docs/courses.md "Generated families"). Host only.
traverse_add_library(
  traverse_sim_course
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/course_loader.cpp ${CMAKE_CURRENT_SOURCE_DIR}/geo_frame.cpp
          ${CMAKE_CURRENT_SOURCE_DIR}/course_generator.cpp
  LIBS traverse_sim_world traverse_rcs_config traverse::geographiclib)
# A course's goal as a mission goal file (course_goal.hpp): the lockstep runner's and traverse-sim's.
traverse_add_library(traverse_sim_course_goal SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/course_goal.cpp
                     LIBS traverse_sim_course traverse_supervisor)
