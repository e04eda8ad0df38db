# The simulated world (DESIGN.md section 8): materials, height field, objects, sky, the builder
# from a WorldSpec and the true-cost export. Host only; see docs/simulator.md.
traverse_add_library(
  traverse_sim_world
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/material.cpp ${CMAKE_CURRENT_SOURCE_DIR}/value_noise.cpp
          ${CMAKE_CURRENT_SOURCE_DIR}/grid.cpp ${CMAKE_CURRENT_SOURCE_DIR}/object_index.cpp ${CMAKE_CURRENT_SOURCE_DIR}/sky.cpp
          ${CMAKE_CURRENT_SOURCE_DIR}/world.cpp ${CMAKE_CURRENT_SOURCE_DIR}/world_builder.cpp
          ${CMAKE_CURRENT_SOURCE_DIR}/true_cost_export.cpp)
