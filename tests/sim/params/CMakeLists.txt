# The simulator's parameter tables against their shipped TOML files and docs/config.md (issue 25:
# one definition per parameter). Host only, like the rest of tests/sim.
traverse_add_test(sim_params_test
                  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/sim_params_test.cpp
                  LIBS traverse_sim_camera
                  LABELS sim TIMEOUT 60)
target_compile_definitions(sim_params_test PRIVATE TRAVERSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
