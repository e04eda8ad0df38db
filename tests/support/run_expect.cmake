# Runs a program and checks both its exit code and its output, for tests of whole programs
# (ctest's WILL_FAIL would also pass on a crash, and its output regexes ignore the exit code).
#   cmake -DPROGRAM=path [-DEMULATOR=a|b] -DARGS=x|y|z -DEXPECT_EXIT=n -DEXPECT_OUTPUT=regex
#         [-DREJECT_OUTPUT=regex] -P run_expect.cmake
# Lists are separated by '|' so they survive the trip through add_test.
string(REPLACE "|" ";" emulator "${EMULATOR}")
string(REPLACE "|" ";" args "${ARGS}")
execute_process(COMMAND ${emulator} ${PROGRAM} ${args}
                RESULT_VARIABLE exit_code OUTPUT_VARIABLE out ERROR_VARIABLE err)
set(all "${out}${err}")
message("${all}")
if(NOT "${exit_code}" STREQUAL "${EXPECT_EXIT}")
  message(FATAL_ERROR "expected exit code ${EXPECT_EXIT}, got '${exit_code}'")
endif()
if(DEFINED EXPECT_OUTPUT AND NOT all MATCHES "${EXPECT_OUTPUT}")
  message(FATAL_ERROR "output does not match: ${EXPECT_OUTPUT}")
endif()
if(DEFINED REJECT_OUTPUT AND all MATCHES "${REJECT_OUTPUT}")
  message(FATAL_ERROR "output matches what it must not: ${REJECT_OUTPUT}")
endif()
