# The operator station (docs/ocu.md): unit tests of the JSON value encoder, the Foxglove framing,
# the well-known schema conversions, the parameters and the key file; then real clients against a
# real traverse-ocu (tests/ocu/*.mjs, node from ocu/node_modules).
traverse_add_test(ocu_unit_test
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/json_value_test.cpp
          ${CMAKE_CURRENT_SOURCE_DIR}/foxglove_protocol_test.cpp
          ${CMAKE_CURRENT_SOURCE_DIR}/well_known_test.cpp
          ${CMAKE_CURRENT_SOURCE_DIR}/parameters_test.cpp
          ${CMAKE_CURRENT_SOURCE_DIR}/operator_key_test.cpp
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
