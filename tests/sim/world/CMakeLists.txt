# Tests of the simulated world (DESIGN.md section 8): queries with known answers, the builder's
# features and determinism, the true-cost export.
traverse_add_test(sim_world_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/world_test.cpp
                  LIBS traverse_sim_world LABELS sim TIMEOUT 120)
