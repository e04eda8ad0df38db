# The planner's must-show in closed loop (issue 30 item 3; docs/planner.md "Any-angle paths"):
# the baseline controller on the empty field with the goal at 22.5 degrees, against the course's
# floor. Host only (the simulator); each of its two runs about 25 s of wall time at 256x192 in
# release, about 6 minutes under the sanitizers.
if(NOT CMAKE_CROSSCOMPILING)
  traverse_add_test(any_angle_field_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/any_angle_field_test.cpp
                    LIBS traverse_closed_loop LABELS integration TIMEOUT 1500)
  target_compile_definitions(any_angle_field_test PRIVATE TRAVERSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
