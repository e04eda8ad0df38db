# The demo controller end to end: lockstep repeatability, the handshake through the supervisor,
# zero allocations over whole board cycles, config mistakes as the user sees them.
traverse_add_test(demo_board_test SOURCES demo_board_test.cpp LIBS traverse_boards TIMEOUT 120)
target_compile_definitions(demo_board_test PRIVATE TRAVERSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The real program: a bad config exits non-zero, and says where the mistake is.
set(bad_config ${CMAKE_CURRENT_SOURCE_DIR}/bad_unknown_key.toml)
add_test(NAME traverse_demo_bad_config_exits_nonzero
         COMMAND traverse demo --config ${bad_config} --lockstep --seconds 1)
set_tests_properties(traverse_demo_bad_config_exits_nonzero PROPERTIES WILL_FAIL TRUE TIMEOUT 60)
add_test(NAME traverse_demo_bad_config_names_file_line_key
         COMMAND traverse demo --config ${bad_config} --lockstep --seconds 1)
set_tests_properties(traverse_demo_bad_config_names_file_line_key PROPERTIES TIMEOUT 60
  PASS_REGULAR_EXPRESSION "bad_unknown_key.toml:9:[0-9]+: key 'queu': unknown key")
add_test(NAME traverse_demo_lockstep_runs
         COMMAND traverse demo --config ${PROJECT_SOURCE_DIR}/config/demo/channels.toml --lockstep
                 --seconds 3 --quiet --instance ctest_lockstep)
set_tests_properties(traverse_demo_lockstep_runs PROPERTIES TIMEOUT 120
  PASS_REGULAR_EXPRESSION "samples used 150, missed 0, bad 0")
