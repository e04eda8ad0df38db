# Tests of the course files and their loader (DESIGN.md section 8; docs/courses.md): every course
# in config/courses loads and builds, and each kind of mistake gets its file:line:key message.
traverse_add_test(sim_course_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/course_test.cpp
                  LIBS traverse_sim_course LABELS sim TIMEOUT 300)
target_compile_definitions(sim_course_test PRIVATE TRAVERSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
