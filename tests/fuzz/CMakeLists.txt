# libFuzzer targets for every parser that reads bytes from outside (DESIGN.md: bad input is
# counted and dropped, never a crash) and every loader of a file the controller, the simulator or
# the tools read (tests/fuzz/README.md lists them). `ctest --preset fuzz` runs each for a bounded
# time, starting from its seed corpus (tests/fuzz/corpus/<name>/, or tests/fixtures/fuzz/<name>/
# for the first parsers); new inputs go to the build folder.
set(TRAVERSE_FUZZ_SECONDS 20 CACHE STRING "How long ctest runs each fuzzer of a byte-stream parser")
set(TRAVERSE_FUZZ_LOADER_SECONDS 5 CACHE STRING "How long ctest runs each fuzzer of a file loader")

# traverse_add_fuzzer(NAME SOURCES ... LIBS ... [SECONDS s] [DICT file])
function(traverse_add_fuzzer name)
  cmake_parse_arguments(ARG "" "SECONDS;DICT" "SOURCES;LIBS" ${ARGN})
  if(NOT ARG_SECONDS)
    set(ARG_SECONDS ${TRAVERSE_FUZZ_SECONDS})
  endif()
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE TRAVERSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  set(seeds ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  if(NOT IS_DIRECTORY ${seeds})
    set(seeds ${PROJECT_SOURCE_DIR}/tests/fixtures/fuzz/${name})
  endif()
  set(dict)
  if(ARG_DICT)
    set(dict -dict=${CMAKE_CURRENT_SOURCE_DIR}/${ARG_DICT})
  endif()
  set(corpus ${CMAKE_CURRENT_BINARY_DIR}/corpus/${name})
  file(MAKE_DIRECTORY ${corpus})
  add_test(NAME ${name}
           COMMAND ${name} -max_total_time=${ARG_SECONDS} -timeout=10 -rss_limit_mb=2048
                   -print_final_stats=1 ${dict} ${corpus} ${seeds})
  set_tests_properties(${name} PROPERTIES TIMEOUT 300 LABELS fuzz)
endfunction()

traverse_add_fuzzer(fuzz_wire SOURCES fuzz_wire.cpp LIBS traverse_rcs_wire)
# The operator gate: raw, sealed (the right key) and replayed commands (docs/security.md).
traverse_add_fuzzer(fuzz_operator_gate SOURCES fuzz_operator_gate.cpp LIBS traverse_operator_gate)
traverse_add_fuzzer(fuzz_imu SOURCES fuzz_imu.cpp LIBS traverse_imu)
traverse_add_fuzzer(fuzz_candump SOURCES fuzz_candump.cpp LIBS traverse_can)
traverse_add_fuzzer(fuzz_nmea SOURCES fuzz_nmea.cpp LIBS traverse_nmea)
traverse_add_fuzzer(fuzz_dbc_frame SOURCES fuzz_dbc_frame.cpp LIBS traverse_vehicle_protocol)
traverse_add_fuzzer(fuzz_dbc_parse SOURCES fuzz_dbc_parse.cpp LIBS traverse_vehicle_protocol)

# File loaders (issue 29 item 10): saved files, TOML configs and courses, Moving AI benchmarks,
# recorded images and their index, the stereo calibration.
set(loader_seconds SECONDS ${TRAVERSE_FUZZ_LOADER_SECONDS})
traverse_add_fuzzer(fuzz_saved_file SOURCES fuzz_saved_file.cpp LIBS traverse_rcs_saved_file
                    ${loader_seconds})
traverse_add_fuzzer(fuzz_map_memory SOURCES fuzz_map_memory.cpp LIBS traverse_map_memory
                    ${loader_seconds})
traverse_add_fuzzer(fuzz_route_file SOURCES fuzz_route_file.cpp LIBS traverse_route
                    ${loader_seconds})
# The colour and terrain libraries also hold their TOML loaders, whose rows (perception/
# config_rows.hpp) take doubles as template arguments, which clang 14 cannot compile yet: these two
# fuzzers build the model files' sources themselves instead of linking those libraries.
set(colour_dir ${PROJECT_SOURCE_DIR}/perception/colour_model)
traverse_add_fuzzer(fuzz_colour_models
                    SOURCES fuzz_colour_models.cpp ${colour_dir}/colour_histogram.cpp
                            ${colour_dir}/model_set.cpp
                    LIBS traverse_msg traverse_rcs_saved_file traverse_rcs_wire ${loader_seconds})
set(terrain_dir ${PROJECT_SOURCE_DIR}/perception/terrain_learning)
traverse_add_fuzzer(fuzz_terrain_models
                    SOURCES fuzz_terrain_models.cpp ${terrain_dir}/terrain_features.cpp
                            ${terrain_dir}/terrain_learner.cpp
                    LIBS traverse_scrolling_grid traverse_vehicle_frame traverse_obstacles
                         traverse_msg traverse_rcs_saved_file traverse_rcs_wire ${loader_seconds})
traverse_add_fuzzer(fuzz_config SOURCES fuzz_config.cpp DICT toml.dict
                    LIBS traverse_rcs_config traverse_cost_table traverse_follower traverse_pose
                         traverse_behaviours ${loader_seconds})
traverse_add_fuzzer(fuzz_course SOURCES fuzz_course.cpp DICT toml.dict LIBS traverse_sim_course
                    ${loader_seconds})
traverse_add_fuzzer(fuzz_movingai SOURCES fuzz_movingai.cpp DICT numbers.dict LIBS traverse_movingai
                    ${loader_seconds})
traverse_add_fuzzer(fuzz_pnm SOURCES fuzz_pnm.cpp LIBS traverse_camera_recorded ${loader_seconds})
# Recordings (docs/recording.md): our MCAP reader, for replay.
traverse_add_fuzzer(fuzz_mcap_reader SOURCES fuzz_mcap_reader.cpp
                    LIBS traverse_mcap traverse_rcs_saved_file traverse_rcs_wire ${loader_seconds})
traverse_add_fuzzer(fuzz_recorded_index SOURCES fuzz_recorded_index.cpp LIBS traverse_camera_frame
                    ${loader_seconds})
traverse_add_fuzzer(fuzz_stereo_calibration SOURCES fuzz_stereo_calibration.cpp DICT numbers.dict
                    LIBS traverse_rectify ${loader_seconds})
