# Tests of the course files and their loader (DESIGN.md section 8; docs/courses.md): every course
# in config/courses loads and builds, and each kind of mistake gets its file:line:key message.
traverse_add_test(sim_course_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/course_test.cpp
                  LIBS traverse_sim_course LABELS sim TIMEOUT 300)
target_compile_definitions(sim_course_test PRIVATE TRAVERSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# The generated course families: they load, write back to the same text, vary with the seed, and
# have what each family is named for (cheap: no world is built).
traverse_add_test(sim_course_generator_test
                  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/course_generator_test.cpp
                  LIBS traverse_sim_course LABELS sim TIMEOUT 120)
target_compile_definitions(sim_course_generator_test
                           PRIVATE TRAVERSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# Each family's courses have a floor (two seeds a family: the worlds are built, so it is slow
# under the sanitizers).
traverse_add_test(sim_course_generate_floor_test
                  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/course_generate_floor_test.cpp
                  LIBS traverse_course_generate LABELS sim TIMEOUT 1500)
# The course's goal and the goal tolerance both judges of a run use.
traverse_add_test(sim_course_goal_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/course_goal_test.cpp
                  LIBS traverse_sim_course_goal LABELS sim)
