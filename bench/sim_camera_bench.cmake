# Render time of the simulator's stereo pair at 128x96, 256x192 and 512x384 (absolute times: the
# renderer has no peer; it bounds how fast a closed-loop run can go).
traverse_add_executable(sim_camera_bench SOURCES ${CMAKE_CURRENT_LIST_DIR}/sim_camera_bench.cpp
                        LIBS traverse_sim_camera traverse_sim_course)
target_compile_definitions(sim_camera_bench PRIVATE TRAVERSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
