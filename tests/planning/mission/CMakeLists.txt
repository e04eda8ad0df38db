# Tests of the BG2 supervisor logic (DESIGN.md sections 1 and 7): mission outcomes at exact times
# in virtual time, health watching, the commands issued, and the goal and config files.
traverse_add_test(mission_supervisor_test
                  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/mission_supervisor_test.cpp
                  LIBS traverse_supervisor LABELS planning TIMEOUT 120)
traverse_add_test(supervisor_files_test
                  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/supervisor_files_test.cpp
                  LIBS traverse_supervisor LABELS planning TIMEOUT 120)
target_compile_definitions(supervisor_files_test PRIVATE TRAVERSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
