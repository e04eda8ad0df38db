# libFuzzer targets for every parser that reads bytes from outside (DESIGN.md: bad input is
# counted and dropped, never a crash). `ctest --preset fuzz` runs each for a bounded time, starting
# from its seed corpus in tests/fixtures/fuzz/<name>/; new inputs go to the build folder.
set(TRAVERSE_FUZZ_SECONDS 20 CACHE STRING "How long ctest runs each fuzzer")

# traverse_add_fuzzer(NAME SOURCES ... LIBS ...)
function(traverse_add_fuzzer name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  set(seeds ${PROJECT_SOURCE_DIR}/tests/fixtures/fuzz/${name})
  set(corpus ${CMAKE_CURRENT_BINARY_DIR}/corpus/${name})
  file(MAKE_DIRECTORY ${corpus})
  add_test(NAME ${name}
           COMMAND ${name} -max_total_time=${TRAVERSE_FUZZ_SECONDS} -timeout=10 -rss_limit_mb=2048
                   -print_final_stats=1 ${corpus} ${seeds})
  set_tests_properties(${name} PROPERTIES TIMEOUT 300 LABELS fuzz)
endfunction()

traverse_add_fuzzer(fuzz_wire SOURCES fuzz_wire.cpp LIBS traverse_rcs_wire)
traverse_add_fuzzer(fuzz_imu SOURCES fuzz_imu.cpp LIBS traverse_imu)
traverse_add_fuzzer(fuzz_candump SOURCES fuzz_candump.cpp LIBS traverse_can)
traverse_add_fuzzer(fuzz_nmea SOURCES fuzz_nmea.cpp LIBS traverse_nmea)
traverse_add_fuzzer(fuzz_dbc_frame SOURCES fuzz_dbc_frame.cpp LIBS traverse_vehicle_protocol)
target_compile_definitions(fuzz_dbc_frame PRIVATE TRAVERSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
traverse_add_fuzzer(fuzz_dbc_parse SOURCES fuzz_dbc_parse.cpp LIBS traverse_vehicle_protocol)
