# The simulated vehicle on a course, whole (DESIGN.md section 8; docs/simulator.md "The rig"):
# world, dynamics and every sensor on the simulator's end of its link. Host only.
traverse_add_library(
  traverse_sim_rig
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/sim_rig.cpp
  LIBS traverse_sim_camera traverse_sim_sensors traverse_sim_course traverse_sim_world
       traverse_sim_vehicle traverse_vehicle_protocol)
