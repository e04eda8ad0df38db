# The demo controller end to end: lockstep repeatability, the handshake through the supervisor,
# zero allocations over whole board cycles, config mistakes as the user sees them.
traverse_add_test(demo_board_test SOURCES demo_board_test.cpp LIBS traverse_boards TIMEOUT 120)
target_compile_definitions(demo_board_test PRIVATE TRAVERSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The real program: a bad config exits 1 and says where the mistake is; a good one runs to the
# end with every sample accounted for and exits 0.
traverse_add_program_test(traverse_demo_bad_config TARGET traverse EXIT 1
  ARGS demo --config ${CMAKE_CURRENT_SOURCE_DIR}/bad_unknown_key.toml --lockstep --seconds 1
  OUTPUT "bad_unknown_key.toml:9:[0-9]+: key 'queu': unknown key")
traverse_add_program_test(traverse_demo_missing_config TARGET traverse EXIT 1
  ARGS demo --config ${CMAKE_CURRENT_SOURCE_DIR}/no_such_file.toml --lockstep --seconds 1
  OUTPUT "no_such_file.toml:0:")
traverse_add_program_test(traverse_demo_lockstep TARGET traverse EXIT 0
  ARGS demo --config ${PROJECT_SOURCE_DIR}/config/demo/channels.toml --lockstep --seconds 3
       --quiet --instance ctest_lockstep
  OUTPUT "samples used 150, missed 0, bad 0")
traverse_add_program_test(traverse_demo_real_time TARGET traverse EXIT 0
  ARGS demo --config ${PROJECT_SOURCE_DIR}/config/demo/channels.toml --seconds 2 --no-rt
       --instance ctest_real_time
  OUTPUT "final hierarchy.*decider +DONE +ok.*timing summary \\(real time\\)")
traverse_add_program_test(traverse_help TARGET traverse EXIT 0 ARGS demo --help
  OUTPUT "--lockstep")

# The driver tools, as a user runs them.
traverse_add_program_test(traverse_nmea_json TARGET traverse EXIT 0
  ARGS nmea --json ${PROJECT_SOURCE_DIR}/tests/fixtures/nmea/triton400.log
  OUTPUT "\\{\"time\":\"2013-04-01T03:01:29.000Z\",\"lat\":26.636210000,\"lon\":-80.189820000,.*truncated 1")
traverse_add_program_test(traverse_nmea_missing_file TARGET traverse EXIT 1
  ARGS nmea ${CMAKE_CURRENT_SOURCE_DIR}/no_such.log OUTPUT "no_such.log: No such file")
traverse_add_program_test(traverse_can_decode_json TARGET traverse EXIT 0
  ARGS can decode --json --dbc ${PROJECT_SOURCE_DIR}/tests/fixtures/dbc/motohawk.dbc
       ${PROJECT_SOURCE_DIR}/tests/fixtures/candump/motohawk_trace.log
  OUTPUT "\"Temperature\":250.55,\"AverageRadius\":3.2,\"Enable\":1.*\"Temperature\":229.53.*unknown id 0x123: 1 frames")
traverse_add_program_test(traverse_can_decode_bad_dbc TARGET traverse EXIT 1
  ARGS can decode --dbc ${PROJECT_SOURCE_DIR}/tests/fixtures/dbc/bad_message_length.dbc
       ${PROJECT_SOURCE_DIR}/tests/fixtures/candump/motohawk_trace.log
  OUTPUT "bad_message_length.dbc:40:2: signal 'Signal1'.*lies outside message 'Message1'")
traverse_add_program_test(traverse_can_dump_no_interface TARGET traverse EXIT 1
  ARGS can dump nosuchcan0 --max-frames 1 OUTPUT "cannot open CAN interface 'nosuchcan0'")

# `traverse sim snapshot` (host only: sim/ is not built for the boards): the files and their
# sizes, depth against the calibration on flat ground, the pose at T, errors naming the file.
if(NOT CMAKE_CROSSCOMPILING)
  find_package(OpenCV REQUIRED COMPONENTS core imgcodecs)
  traverse_add_test(sim_snapshot_command_test SOURCES sim_snapshot_command_test.cpp
    LIBS traverse_sim_snapshot_command opencv_core opencv_imgcodecs LABELS sim TIMEOUT 300)
  target_compile_definitions(sim_snapshot_command_test
    PRIVATE TRAVERSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  traverse_add_program_test(traverse_sim_snapshot_smoke TARGET traverse EXIT 0
    ARGS sim snapshot --course smoke --width 128 --height 96
         --out ${CMAKE_CURRENT_BINARY_DIR}/snapshot_smoke
    OUTPUT "course smoke .*left_eye_left.png 128x96.*right_eye_right_depth.pfm.*right_eye_calib.yaml.*overhead.png")
  traverse_add_program_test(traverse_sim_snapshot_missing_course TARGET traverse EXIT 1
    ARGS sim snapshot --course no_such_course --out ${CMAKE_CURRENT_BINARY_DIR}/snapshot_missing
    OUTPUT "error: config/courses/no_such_course.toml:0:")
  traverse_add_program_test(traverse_sim_snapshot_help TARGET traverse EXIT 0
    ARGS sim snapshot --help OUTPUT "straight line from the start.*--eye")
endif()

# The report arithmetic of `traverse run` (host only, like the runner itself).
if(NOT CMAKE_CROSSCOMPILING)
  traverse_add_test(run_report_test SOURCES run_report_test.cpp LIBS traverse_closed_loop
                    TIMEOUT 60)
  traverse_add_test(course_floor_test SOURCES course_floor_test.cpp LIBS traverse_closed_loop
                    TIMEOUT 120)
endif()
