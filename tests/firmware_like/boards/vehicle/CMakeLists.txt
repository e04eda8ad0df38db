# The vehicle image (docs/vehicle.md): its vehicle file and rate-group table as users write them.
traverse_add_test(vehicle_file_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/vehicle_file_test.cpp
                  LIBS traverse_vehicle_image)
target_compile_definitions(vehicle_file_test PRIVATE TRAVERSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# The fault reports' lines (docs/faults.md), from the nodes' published figures.
traverse_add_test(fault_reports_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/fault_reports_test.cpp
                  LIBS traverse_vehicle_image)

# The command line as the installed program answers it, and start-up failures as the operator
# sees them. Every test here also runs in the aarch64 and armhf presets under qemu-user
# (toolchain/test.sh runs every test of the cross presets), so the cross-built traverse-vehicle
# is shown to start there.
traverse_add_program_test(traverse_vehicle_help TARGET traverse-vehicle ARGS --help EXIT 0
  OUTPUT "--vehicle.*--goal.*--state.*--seconds.*--start.*--version")
traverse_add_program_test(traverse_vehicle_version TARGET traverse-vehicle ARGS --version EXIT 0
  OUTPUT "^traverse-vehicle ${PROJECT_VERSION} \\(commit [0-9a-f]+(-dirty)?\\)")
# No vehicle file: exit 1 (not 2: the command line itself is well formed) and the path named.
traverse_add_program_test(traverse_vehicle_missing_file TARGET traverse-vehicle
  ARGS --vehicle /nonexistent/traverse/vehicle.toml --goal /nonexistent/goal.toml EXIT 1
  OUTPUT "/nonexistent/traverse/vehicle.toml")
# A required option left out is a usage error (exit 2), which the unit does not restart.
traverse_add_program_test(traverse_vehicle_usage TARGET traverse-vehicle ARGS --goal g.toml
  EXIT 2 OUTPUT "--vehicle is required")

traverse_add_test(vehicle_devices_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/vehicle_devices_test.cpp
                  LIBS traverse_vehicle_image TIMEOUT 120)
target_compile_definitions(vehicle_devices_test PRIVATE TRAVERSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# A missing operator key file: one line naming it, exit 1, before any device is opened.
# (A good goal: the goal file is read before anything else the vehicle file names.)
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/operator_key_goal.toml
     "[goal]\nutm_zone = 18\nhemisphere = \"north\"\neasting = 308100.0\nnorthing = 4333500.0\n")
traverse_add_program_test(traverse_vehicle_missing_operator_key TARGET traverse-vehicle
  ARGS --vehicle ${PROJECT_SOURCE_DIR}/tests/fixtures/vehicle_missing_operator_key.toml
       --goal ${CMAKE_CURRENT_BINARY_DIR}/operator_key_goal.toml EXIT 1
  OUTPUT "operator key: /nonexistent/traverse/operator.key:0:0: cannot open key file")
