# GoogleTest built from Debian's source package with the current toolchain and sanitizers, so the
# host, the sanitizer presets and the cross presets all use the same test framework.
set(INSTALL_GTEST OFF CACHE BOOL "" FORCE)
set(BUILD_GMOCK ON CACHE BOOL "" FORCE)
add_subdirectory(/usr/src/googletest ${CMAKE_BINARY_DIR}/_googletest EXCLUDE_FROM_ALL SYSTEM)

# traverse_add_test(NAME SOURCES ... [LIBS ...] [LABELS ...] [TIMEOUT s])
# One ctest entry per test binary; the allocation guard is linked into every one.
# Label `concurrency` marks tests that the ThreadSanitizer preset runs.
function(traverse_add_test name)
  cmake_parse_arguments(ARG "" "TIMEOUT" "SOURCES;LIBS;LABELS" ${ARGN})
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 300)
  endif()
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} traverse_test_support GTest::gmock
                        GTest::gtest_main traverse_warnings)
  add_test(NAME ${name} COMMAND ${name})
  # OpenCV's thread pool hangs under qemu on two cores; the executive owns all threads anyway.
  set_tests_properties(${name} PROPERTIES TIMEOUT ${ARG_TIMEOUT} LABELS "${ARG_LABELS}"
                       ENVIRONMENT "OPENCV_FOR_THREADS_NUM=1;OMP_NUM_THREADS=1")
endfunction()

# traverse_add_program_test(NAME TARGET t ARGS ... EXIT n OUTPUT regex)
# Runs a program of ours (under the cross emulator when there is one) and checks its exit code
# and output; sanitizer reports and faults always fail it.
function(traverse_add_program_test name)
  cmake_parse_arguments(ARG "" "TARGET;EXIT;OUTPUT;TIMEOUT" "ARGS" ${ARGN})
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 120)
  endif()
  list(JOIN ARG_ARGS "|" args)
  list(JOIN CMAKE_CROSSCOMPILING_EMULATOR "|" emulator)
  add_test(NAME ${name}
           COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:${ARG_TARGET}> "-DEMULATOR=${emulator}"
                   "-DARGS=${args}" -DEXPECT_EXIT=${ARG_EXIT} "-DEXPECT_OUTPUT=${ARG_OUTPUT}"
                   "-DREJECT_OUTPUT=runtime error|AddressSanitizer|LeakSanitizer|ThreadSanitizer"
                   -P ${PROJECT_SOURCE_DIR}/tests/support/run_expect.cmake)
  set_tests_properties(${name} PROPERTIES TIMEOUT ${ARG_TIMEOUT})
endfunction()
