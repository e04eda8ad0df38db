# The report arithmetic of `traverse run` and the course floor.
traverse_add_test(run_report_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/run_report_test.cpp
                  LIBS traverse_closed_loop TIMEOUT 60)
traverse_add_test(course_floor_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/course_floor_test.cpp
                  LIBS traverse_closed_loop TIMEOUT 120)
# `traverse eval`'s statistics, result files and summary, with known answers.
traverse_add_test(eval_command_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/eval_command_test.cpp
                  LIBS traverse_eval_command LABELS sim)
