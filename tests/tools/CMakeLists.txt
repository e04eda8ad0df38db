# Tests of the host tools (tools/): each command's library with known answers, and the `traverse`
# program as a user runs it (exit codes and what it prints).
traverse_add_test(nmea_command_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/nmea_command_test.cpp
                  LIBS traverse_nmea_command TIMEOUT 60)
target_compile_definitions(nmea_command_test PRIVATE TRAVERSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
traverse_add_test(can_dump_command_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/can_dump_command_test.cpp
                  LIBS traverse_can_commands LABELS drivers TIMEOUT 60)
foreach(test can_decode_command_test can_dump_decoded_test)
  traverse_add_test(${test} SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/${test}.cpp
                    LIBS traverse_can_commands LABELS drivers TIMEOUT 60)
  target_compile_definitions(${test} PRIVATE TRAVERSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()

find_package(OpenCV REQUIRED COMPONENTS core imgcodecs)
# The tools' image reader: header sizes of every format, bombs and non-files refused unread.
traverse_add_test(image_file_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/image_file_test.cpp
                  LIBS traverse_image_file LABELS tools TIMEOUT 60)
target_compile_definitions(image_file_test PRIVATE TRAVERSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
traverse_add_test(stereo_command_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/stereo_command_test.cpp
                  LIBS traverse_stereo_command traverse_camera_pnm LABELS perception TIMEOUT 120)
traverse_add_test(classify_command_test
                  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/classify_command_test.cpp
                  LIBS traverse_classify_command opencv_imgcodecs opencv_core LABELS perception
                       TIMEOUT 120)
target_compile_definitions(classify_command_test PRIVATE TRAVERSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# `traverse calibrate stereo`: OpenCV's 13 sample pairs give the recorded calibration, the
# simulated rig's chessboard views give back the rig, bad input is refused naming the file.
traverse_add_test(stereo_calibrate_command_test
                  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/stereo_calibrate_command_test.cpp
                  LIBS traverse_stereo_calibrate_command traverse_sim_chessboard opencv_core
                       opencv_imgcodecs LABELS perception TIMEOUT 300)
target_compile_definitions(stereo_calibrate_command_test
                           PRIVATE TRAVERSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# ... and as a user runs it: --help, a missing list named, the old traverse_stereo_calibrate
# command line giving the same calibration.
traverse_add_program_test(traverse_calibrate_stereo_help TARGET traverse EXIT 0
  ARGS calibrate stereo --help OUTPUT "--list.*--board-cols.*--board-rows.*--square.*--out")
traverse_add_program_test(traverse_calibrate_stereo_missing_list TARGET traverse EXIT 1
  ARGS calibrate stereo --list ${CMAKE_CURRENT_SOURCE_DIR}/no_such_list.xml --board-cols 9
       --board-rows 6 --square 0.025 --out ${CMAKE_CURRENT_BINARY_DIR}/none.yml
  OUTPUT "error: .*no_such_list\\.xml: cannot open the image list")
traverse_add_program_test(traverse_stereo_calibrate_old_command_line
  TARGET traverse_stereo_calibrate EXIT 0 TIMEOUT 300
  ARGS ${CMAKE_CURRENT_BINARY_DIR}/old_command_line.yml 9 6 1.0
       /usr/share/doc/opencv-doc/examples/data/stereo_calib.xml
  OUTPUT "13 of 13 pairs used.*stereo: rms 0\\.318 px, baseline 3\\.3351")
traverse_add_program_test(traverse_stereo_calibrate_old_usage TARGET traverse_stereo_calibrate
  EXIT 1 ARGS only_one_argument OUTPUT "usage: traverse_stereo_calibrate OUT.yml COLS ROWS")

# `traverse sim snapshot`: the files and their sizes, depth against the calibration on flat ground,
# the pose at T, errors naming the file.
traverse_add_test(sim_snapshot_command_test
                  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/sim_snapshot_command_test.cpp
                  LIBS traverse_sim_snapshot_command opencv_core opencv_imgcodecs LABELS sim
                  TIMEOUT 300)
target_compile_definitions(sim_snapshot_command_test
                           PRIVATE TRAVERSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The demo board through the real program: a bad config exits 1 and says where the mistake is; a
# good one runs to the end with every sample accounted for and exits 0.
traverse_add_program_test(traverse_demo_bad_config TARGET traverse EXIT 1
  ARGS demo --config ${PROJECT_SOURCE_DIR}/tests/firmware_like/boards/demo/bad_unknown_key.toml --lockstep --seconds 1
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
# A directory read as a log printed nothing and exited 0; now refused, exit 1.
traverse_add_program_test(traverse_nmea_directory TARGET traverse EXIT 1
  ARGS nmea ${CMAKE_CURRENT_SOURCE_DIR}
  OUTPUT "tools: not a regular file, FIFO or terminal \\(a directory\\)")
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

traverse_add_program_test(traverse_sim_snapshot_smoke TARGET traverse EXIT 0
  ARGS sim snapshot --course smoke --width 128 --height 96
       --out ${CMAKE_CURRENT_BINARY_DIR}/snapshot_smoke
  OUTPUT "course smoke .*left_eye_left.png 128x96.*right_eye_right_depth.pfm.*right_eye_calib.yaml.*overhead.png")
traverse_add_program_test(traverse_sim_snapshot_missing_course TARGET traverse EXIT 1
  ARGS sim snapshot --course no_such_course --out ${CMAKE_CURRENT_BINARY_DIR}/snapshot_missing
  OUTPUT "error: config/courses/no_such_course.toml:0:")
traverse_add_program_test(traverse_sim_snapshot_help TARGET traverse EXIT 0
  ARGS sim snapshot --help OUTPUT "straight line from the start.*--eye")

# `traverse stereo` on the aloe pair: a PFM of the right size; a missing file is named.
set(aloe ${PROJECT_SOURCE_DIR}/tests/fixtures/stereo)
traverse_add_program_test(traverse_stereo_aloe_pfm TARGET traverse EXIT 0 TIMEOUT 300
  ARGS stereo --left ${aloe}/aloeL.jpg --right ${aloe}/aloeR.jpg --num-disp 128 --block 9
       --out ${CMAKE_CURRENT_BINARY_DIR}/aloe.pfm
  OUTPUT "aloe\\.pfm: Pf 1282x1110, matcher ours, 128 disparities")
set_tests_properties(traverse_stereo_aloe_pfm PROPERTIES FIXTURES_SETUP aloe_pfm)
add_test(NAME traverse_stereo_aloe_pfm_file
         COMMAND ${CMAKE_COMMAND} -DFILE=${CMAKE_CURRENT_BINARY_DIR}/aloe.pfm -DWIDTH=1282
                 -DHEIGHT=1110 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_pfm.cmake)
set_tests_properties(traverse_stereo_aloe_pfm_file PROPERTIES FIXTURES_REQUIRED aloe_pfm)
traverse_add_program_test(traverse_stereo_missing_file TARGET traverse EXIT 1
  ARGS stereo --left ${aloe}/no_such_left.png --right ${aloe}/aloeR.jpg
       --out ${CMAKE_CURRENT_BINARY_DIR}/none.pfm
  OUTPUT "no_such_left\\.png")

# `traverse classify`: lower half grass, upper half sky: the lower 48 reduced rows are ground.
set(colour_fixtures ${PROJECT_SOURCE_DIR}/tests/fixtures/color)
traverse_add_program_test(traverse_classify_half_grass TARGET traverse EXIT 0
  ARGS classify --image ${colour_fixtures}/grass_lower_half.png
       --config ${PROJECT_SOURCE_DIR}/config/color_model.toml
       --out ${CMAKE_CURRENT_BINARY_DIR}/half_grass_overlay.png
  OUTPUT "half_grass_overlay\\.png: 256x192 classified at 128x96: ground 6144, background 6144, undecided 0 of 12288 pixels; models: 1 learned, priors mulch\\(ground\\),white_lime\\(ground\\),orange_fence\\(obstacle\\)")
traverse_add_program_test(traverse_classify_missing_file TARGET traverse EXIT 1
  ARGS classify --image ${colour_fixtures}/no_such_image.png
       --out ${CMAKE_CURRENT_BINARY_DIR}/none.png
  OUTPUT "no_such_image\\.png: no such file")
traverse_add_program_test(traverse_classify_help TARGET traverse EXIT 0 ARGS classify --help
  OUTPUT "--image.*--models.*--out")

# `traverse plan` as a user runs it: the CSV header and known rows (the published lengths), a
# single problem, damaged and missing files reported with file and line.
set(movingai ${PROJECT_SOURCE_DIR}/tests/fixtures/movingai)
traverse_add_program_test(traverse_plan_arena TARGET traverse EXIT 0
  ARGS plan --map ${movingai}/arena.map --scen ${movingai}/arena.map.scen
  OUTPUT "^problem,start_x,start_y,goal_x,goal_y,length,expansions,micros.0,1,11,1,12,1,[0-9]+,[0-9]+.1,1,12,1,10,2,[0-9]+,[0-9]+.2,1,13,4,12,3.41421,[0-9]+,[0-9]+.*159,")
traverse_add_program_test(traverse_plan_den312d TARGET traverse EXIT 0
  ARGS plan --map ${movingai}/den312d.map --scen ${movingai}/den312d.map.scen
  OUTPUT "319,60,12,63,76,125.971,[0-9]+,[0-9]+")
traverse_add_program_test(traverse_plan_one_problem TARGET traverse EXIT 0
  ARGS plan --map ${movingai}/den312d.map --start 60,12 --goal 61,78
  OUTPUT "micros.0,60,12,61,78,124.799,[0-9]+,[0-9]+")
traverse_add_program_test(traverse_plan_bad_map TARGET traverse EXIT 1
  ARGS plan --map ${CMAKE_CURRENT_SOURCE_DIR}/bad_row.map --scen ${movingai}/arena.map.scen
  OUTPUT "bad_row.map:6: row has 3 characters, expected 4")
traverse_add_program_test(traverse_plan_bad_scen TARGET traverse EXIT 1
  ARGS plan --map ${movingai}/den312d.map --scen ${movingai}/arena.map.scen
  OUTPUT "arena.map.scen:2: problem is for a 49x49 map, the map is 65x81")
traverse_add_program_test(traverse_plan_missing_map TARGET traverse EXIT 1
  ARGS plan --map ${CMAKE_CURRENT_SOURCE_DIR}/no_such.map --start 0,0 --goal 1,1
  OUTPUT "no_such.map:0: cannot open file")
traverse_add_program_test(traverse_plan_bad_cell TARGET traverse EXIT 1
  ARGS plan --map ${movingai}/arena.map --start 1x11 --goal 1,12
  OUTPUT "--start .1x11.: expected X,Y")
# A cell outside the map was planned (length -1, exit 0); now refused, exit 1.
traverse_add_program_test(traverse_plan_start_outside_map TARGET traverse EXIT 1
  ARGS plan --map ${movingai}/den312d.map --start -1,-1 --goal 61,78
  OUTPUT "error: --start -1,-1 is outside the map \\(65x81: x 0..64, y 0..80\\)")
traverse_add_program_test(traverse_plan_goal_outside_grid TARGET traverse EXIT 1
  ARGS plan --grid ${CMAKE_CURRENT_SOURCE_DIR}/wall_16.png --start 1,1 --goal 16,3
  OUTPUT "error: --goal 16,3 is outside the map \\(16x16: x 0..15, y 0..15\\)")
# Cost image: a lethal wall (255) down column 8 with a gap in the last row; by hand the path is
# 7 diagonals and 8 straight steps to (7,15), then 8 straight: 16 + 7*sqrt(2) = 25.8995.
traverse_add_program_test(traverse_plan_grid TARGET traverse EXIT 0
  ARGS plan --grid ${CMAKE_CURRENT_SOURCE_DIR}/wall_16.png --start 0,0 --goal 15,15
       --out ${CMAKE_CURRENT_BINARY_DIR}/wall_16_path.png
  OUTPUT "micros.0,0,0,15,15,25.8995,[0-9]+,[0-9]+")
traverse_add_program_test(traverse_plan_grid_not_image TARGET traverse EXIT 1
  ARGS plan --grid ${CMAKE_CURRENT_SOURCE_DIR}/not_an_image.png --start 0,0 --goal 1,1
  OUTPUT "not_an_image.png: cannot read the image")

# `traverse course generate`: the one line (file, family, seed, goal, floor, time limit); an
# unknown family and an unwritable file are named and exit 1; --help names the families.
traverse_add_program_test(traverse_course_generate_pocket TARGET traverse EXIT 0 TIMEOUT 300
  ARGS course generate --family pocket --seed 5 --out ${CMAKE_CURRENT_BINARY_DIR}/pocket_5.toml
       --config ${PROJECT_SOURCE_DIR}/config
  OUTPUT "pocket_5\\.toml: family pocket seed 5, goal [0-9.]+ m at bearing -?[0-9.]+ deg \\(counter-clockwise from east\\), floor [0-9.]+ m in [0-9.]+ s, time limit [0-9]+ s")
traverse_add_program_test(traverse_course_generate_unknown_family TARGET traverse EXIT 1
  ARGS course generate --family swamp --seed 1 --out ${CMAKE_CURRENT_BINARY_DIR}/swamp.toml
       --config ${PROJECT_SOURCE_DIR}/config
  OUTPUT "error: --family swamp: unknown family \\(one of pocket path grass forest fence ditch slope dusk mixed\\)")
traverse_add_program_test(traverse_course_generate_unwritable TARGET traverse EXIT 1 TIMEOUT 300
  ARGS course generate --family fence --seed 1 --out ${CMAKE_CURRENT_BINARY_DIR}/no_such_dir/f.toml
       --config ${PROJECT_SOURCE_DIR}/config
  OUTPUT "error: .*no_such_dir/f\\.toml: cannot create")
traverse_add_program_test(traverse_course_generate_help TARGET traverse EXIT 0
  ARGS course generate --help
  OUTPUT "Families: pocket, path, grass, forest, fence, ditch, slope, dusk, mixed")

# `traverse eval`: mistakes named before anything runs; a worker that fails (here: no comms.toml
# in the config folder) is reported with its family, seed and reason, and the exit status is 1.
traverse_add_program_test(traverse_eval_unknown_family TARGET traverse EXIT 1
  ARGS eval --family swamp --from 0 --out ${CMAKE_CURRENT_BINARY_DIR}/eval_swamp
  OUTPUT "error: --family swamp: unknown family \\(one of pocket path grass forest fence ditch slope dusk mixed\\)")
traverse_add_program_test(traverse_eval_bad_count TARGET traverse EXIT 1
  ARGS eval --family pocket --from 0 --count 0 --out ${CMAKE_CURRENT_BINARY_DIR}/eval_none
  OUTPUT "error: --count 0: 1 to 1000")
traverse_add_program_test(traverse_eval_worker_fails TARGET traverse EXIT 1
  ARGS eval --family pocket --from 7 --count 1 --jobs 1 --out ${CMAKE_CURRENT_BINARY_DIR}/eval_fail
       --config ${CMAKE_CURRENT_BINARY_DIR}/no_such_config --quiet
  OUTPUT "error: pocket seed 7: [^\n]*no_such_config/comms.toml")
traverse_add_program_test(traverse_eval_help TARGET traverse EXIT 0 ARGS eval --help
  OUTPUT "--family.*--from.*--count.*--jobs.*--out")

# `traverse run --course PATH`: the report goes to OUT/<the course's name>/, never to OUT + the
# path; --world-seed writes the course as run there. A name that would leave OUT is refused.
traverse_add_program_test(traverse_run_course_by_path TARGET traverse EXIT 0 TIMEOUT 900
  ARGS run --course ${PROJECT_SOURCE_DIR}/config/courses/smoke.toml --runs 1 --quiet
       --world-seed 99 --out ${CMAKE_CURRENT_BINARY_DIR}/run_by_path
       --config ${PROJECT_SOURCE_DIR}/config
  OUTPUT "smoke: world seed 99, the course as run in [^\n]*/run_by_path/smoke/course\\.toml.*smoke run 1: .*report: [^\n]*/run_by_path/smoke/report\\.md")
file(READ ${PROJECT_SOURCE_DIR}/config/courses/smoke.toml smoke_course)
string(REPLACE "name = \"smoke\"" "name = \"../escape\"" escape_course "${smoke_course}")
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/escape.toml "${escape_course}")
traverse_add_program_test(traverse_run_refuses_a_path_as_name TARGET traverse EXIT 1
  ARGS run --course ${CMAKE_CURRENT_BINARY_DIR}/escape.toml --runs 1 --quiet
       --out ${CMAKE_CURRENT_BINARY_DIR}/run_escape --config ${PROJECT_SOURCE_DIR}/config
  OUTPUT "escape\\.toml: course name '\\.\\./escape' cannot name its report folder: use lower-case letters, digits, '_' and '-'")

# Filesystem errors at start-up (symlink loops as the camera file, the state folder and a saved
# file): a line naming the path and the reason, never an abort (tests/tools/filesystem_errors.cmake).
add_test(NAME traverse_run_filesystem_errors
         COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:traverse>
                 -DCONFIG=${PROJECT_SOURCE_DIR}/config
                 -DWORK=${CMAKE_CURRENT_BINARY_DIR}/filesystem_errors
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/filesystem_errors.cmake)
set_tests_properties(traverse_run_filesystem_errors PROPERTIES TIMEOUT 900 LABELS sim)

# Every program and subcommand against hostile inputs (issue 29's must-show; the cases are in
# hostile_inputs.py): no abort, no crash, no hang, every refusal naming the input. The sanitizer
# builds run slower, so their hang limit is three times the 10 s.
if(TRAVERSE_SANITIZE)
  set(hostile_time_factor 3)
else()
  set(hostile_time_factor 1)
endif()
add_test(NAME hostile_inputs
         COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/hostile_inputs.py
                 --traverse $<TARGET_FILE:traverse> --sim $<TARGET_FILE:traverse-sim>
                 --vehicle $<TARGET_FILE:traverse-vehicle> --ocu $<TARGET_FILE:traverse-ocu>
                 --source ${PROJECT_SOURCE_DIR}
                 --work ${CMAKE_CURRENT_BINARY_DIR}/hostile_inputs
                 --time-factor ${hostile_time_factor})
set_tests_properties(hostile_inputs PROPERTIES TIMEOUT 1800 LABELS tools)

# `traverse peek` (docs/vehicle.md "Shared memory for the operator station"): refusals; the HIL
# smoke test shows it reading a running vehicle image.
traverse_add_program_test(traverse_peek_unknown_channel TARGET traverse EXIT 1
  ARGS peek --vehicle ${PROJECT_SOURCE_DIR}/config/vehicle/sim.toml --channel no.such --seconds 0
  OUTPUT "channels.toml: no shared channel named 'no.such'")
traverse_add_program_test(traverse_peek_no_vehicle_running TARGET traverse EXIT 1
  ARGS peek --vehicle ${PROJECT_SOURCE_DIR}/config/vehicle/lagr.toml --board planner
       --channel wm1.surface --seconds 0
  OUTPUT "/traverse-vehicle.wm1.surface.planner.*is traverse-vehicle running")
