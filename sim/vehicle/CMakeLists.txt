# The simulated vehicle (DESIGN.md section 8; docs/simulator.md): differential drive with motor
# current, slip, collision and bumpers, attitude from the terrain. Host only.
traverse_add_library(
  traverse_sim_vehicle
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/vehicle_params.cpp ${CMAKE_CURRENT_SOURCE_DIR}/vehicle_model.cpp
  LIBS traverse_sim_world traverse_rcs_config)
