# `traverse-sim`: the simulated vehicle as its own process, in real time (DESIGN.md sections 5
# and 8; docs/simulator.md "Real time: traverse-sim"). GPS and IMU on pseudo-terminals, the CAN
# bus on an AF_UNIX SOCK_SEQPACKET socket, both stereo eyes in POSIX shared memory. Host only,
# like the rest of sim/.
traverse_add_library(
  traverse_sim_realtime
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/realtime_sim.cpp ${CMAKE_CURRENT_SOURCE_DIR}/camera_server.cpp
  LIBS traverse_sim_rig traverse_sim_course_goal traverse_sim_camera traverse_camera_shm traverse_sim_faults
       Threads::Threads)
target_compile_definitions(traverse_sim_realtime PRIVATE TRAVERSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
traverse_add_executable(traverse-sim SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/traverse_sim_main.cpp
                        LIBS traverse_sim_realtime)
