# Tests of `traverse-sim` (DESIGN.md sections 5 and 8): the built program is started with fork
# and exec, and the test plays the controller on its pseudo-terminals, CAN socket and camera
# segments.
traverse_add_test(sim_realtime_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/traverse_sim_test.cpp
                  LIBS traverse_serial traverse_nmea traverse_can traverse_vehicle_protocol
                       traverse_camera_shm
                  LABELS sim TIMEOUT 120)
target_compile_definitions(sim_realtime_test PRIVATE TRAVERSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           TRAVERSE_SIM_PROGRAM="$<TARGET_FILE:traverse-sim>")
add_dependencies(sim_realtime_test traverse-sim)

# The camera server in one process: the rig, its render thread and ShmFrameSource readers.
traverse_add_test(sim_camera_server_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/camera_server_test.cpp
                  LIBS traverse_sim_realtime LABELS sim concurrency TIMEOUT 60)
target_compile_definitions(sim_camera_server_test PRIVATE
                           TRAVERSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

traverse_add_program_test(traverse_sim_missing_course TARGET traverse-sim EXIT 1
  ARGS --course no_such_course --config ${PROJECT_SOURCE_DIR}/config
  OUTPUT "config/courses/no_such_course.toml:.*cannot open")
traverse_add_program_test(traverse_sim_help TARGET traverse-sim EXIT 0 ARGS --help
  OUTPUT "--can-socket PATH.*--camera-shm PREFIX.*ShmFrameSource")
traverse_add_program_test(traverse_sim_bad_camera_shm TARGET traverse-sim EXIT 2
  ARGS --course smoke --camera-shm no-slash OUTPUT "--camera-shm: not a shared-memory name")
traverse_add_program_test(traverse_sim_bad_option TARGET traverse-sim EXIT 2
  ARGS --course smoke --speedup fast OUTPUT "--speedup: not a number")
traverse_add_program_test(traverse_sim_fault_help TARGET traverse-sim EXIT 0 ARGS --help
  OUTPUT "--fault KIND@START:DURATION.*can-silence.*can-busoff.*gps-silence.*gps-jump.*imu-garbage.*camera-frozen-left.*cameras-lost")
traverse_add_program_test(traverse_sim_bad_fault TARGET traverse-sim EXIT 2
  ARGS --course smoke --fault gps-silence@30 OUTPUT "--fault 'gps-silence@30': not KIND@START:DURATION")
traverse_add_program_test(traverse_sim_bad_fault_kind TARGET traverse-sim EXIT 2
  ARGS --course smoke --fault gps-lost@1:2 OUTPUT "unknown kind 'gps-lost' \\(one of can-silence")
