# Recordings end to end (docs/recording.md; issue 28): `traverse run --record` on smoke read by
# @mcap/core (tests/record/js, installed by toolchain/setup.sh) and by ours, cut at every chunk
# boundary, and killed with SIGKILL mid-run.
add_test(NAME record_smoke
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/record_smoke_test.sh $<TARGET_FILE:traverse>
                 ${CMAKE_CURRENT_BINARY_DIR}/smoke)
add_test(NAME record_sigkill
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/record_sigkill_test.sh $<TARGET_FILE:traverse>
                 ${CMAKE_CURRENT_BINARY_DIR}/sigkill)
# Under the sanitizer preset a run of smoke takes minutes: generous time-outs.
set_tests_properties(record_smoke record_sigkill PROPERTIES LABELS "record;integration" TIMEOUT 1800)
# The vehicle image recording in a hardware-in-the-loop run (toolchain/hil.sh --record).
add_test(NAME record_hil
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/record_hil_test.sh $<TARGET_FILE:traverse-sim>
                 $<TARGET_FILE:traverse-vehicle> $<TARGET_FILE:traverse>
                 ${CMAKE_CURRENT_BINARY_DIR}/hil)
set_tests_properties(record_hil PROPERTIES LABELS "record;integration;hil" TIMEOUT 300
                     RESOURCE_LOCK hil)
# `traverse replay --check` on a smoke recording: identical with SP1 run again on its recorded
# camera pairs, then the first difference with one node's config changed (the follower's, SP1's
# stereo matcher); --step; pairs thinned to one a second leave SP1 stood in for.
add_test(NAME record_replay
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/record_replay_test.sh $<TARGET_FILE:traverse>
                 ${CMAKE_CURRENT_BINARY_DIR}/replay)
set_tests_properties(record_replay PROPERTIES LABELS "record;integration" TIMEOUT 1800)
