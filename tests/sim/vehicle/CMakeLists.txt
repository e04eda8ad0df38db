# Tests of the simulated vehicle (DESIGN.md section 8): kinematics, motor current, slip,
# collision and bumper, attitude, no allocation per step.
traverse_add_test(sim_vehicle_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/vehicle_test.cpp
                  LIBS traverse_sim_vehicle LABELS sim TIMEOUT 120)
target_compile_definitions(sim_vehicle_test PRIVATE TRAVERSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
