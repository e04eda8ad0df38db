# The operator station (docs/ocu.md): unit tests of the JSON value encoder, the Foxglove framing,
# the well-known schema conversions, the parameters and the key file; then real clients against a
# real traverse-ocu (tests/ocu/*.mjs, node from ocu/node_modules).
traverse_add_test(ocu_unit_test
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/json_value_test.cpp
          ${CMAKE_CURRENT_SOURCE_DIR}/foxglove_protocol_test.cpp
          ${CMAKE_CURRENT_SOURCE_DIR}/well_known_test.cpp
          ${CMAKE_CURRENT_SOURCE_DIR}/parameters_test.cpp
          ${CMAKE_CURRENT_SOURCE_DIR}/keygen_test.cpp
  LIBS traverse_ocu
  LABELS ocu)
target_compile_definitions(ocu_unit_test PRIVATE TRAVERSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# A stand-in vehicle image writing known messages into the shared channels.
traverse_add_executable(ocu_fake_vehicle SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/ocu_fake_vehicle.cpp
                        LIBS traverse_ocu)

# A real Foxglove client against traverse-ocu over the stand-in vehicle (node, ocu/node_modules).
add_test(NAME ocu_foxglove_fake
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/ocu_fake_test.sh $<TARGET_FILE:traverse-ocu>
                 $<TARGET_FILE:ocu_fake_vehicle> ${CMAKE_CURRENT_BINARY_DIR}/fake)
set_tests_properties(ocu_foxglove_fake PROPERTIES LABELS "ocu;integration" TIMEOUT 120)

# The page's command encoder (ocu/web/wire.js) against known answers, in node.
add_test(NAME ocu_wire_js COMMAND node --test ${CMAKE_CURRENT_SOURCE_DIR}/wire_js_test.mjs)
set_tests_properties(ocu_wire_js PROPERTIES LABELS ocu TIMEOUT 60)

# Real clients during a hardware-in-the-loop run on smoke (toolchain/hil.sh --ocu): the Foxglove
# client in node, and chromium headless through playwright-core, which also writes the
# screenshot docs/ocu.md shows (docs/images/ocu.png).
foreach(mode foxglove browser)
  add_test(NAME ocu_${mode}_hil
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/ocu_hil_test.sh ${mode}
                   $<TARGET_FILE:traverse-sim> $<TARGET_FILE:traverse-vehicle>
                   $<TARGET_FILE:traverse-ocu> ${CMAKE_CURRENT_BINARY_DIR}/${mode}_hil
                   ${PROJECT_SOURCE_DIR}/docs/images/ocu.png)
endforeach()
set_tests_properties(ocu_foxglove_hil ocu_browser_hil PROPERTIES LABELS "ocu;integration;hil"
                     TIMEOUT 300 RESOURCE_LOCK hil)

# Stepping a replay from the station (docs/recording.md): the command path by UDP straight to
# `traverse replay --step --vehicle`, then a real click on the page's Step through traverse-ocu.
add_test(NAME ocu_replay
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/ocu_replay_test.sh $<TARGET_FILE:traverse>
                 $<TARGET_FILE:traverse-ocu> ${CMAKE_CURRENT_BINARY_DIR}/replay)
set_tests_properties(ocu_replay PROPERTIES LABELS "ocu;record;integration" TIMEOUT 1800)
