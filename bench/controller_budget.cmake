# The whole controller's compute per rate group at 256x192 and 512x384, and the camera rate that
# fits a two-core board (docs/vehicle.md "Timing budget"): lockstep runs, so the simulator's
# rendering is not counted (plain main, --help).
traverse_add_executable(controller_budget SOURCES ${CMAKE_CURRENT_LIST_DIR}/controller_budget.cpp
                        LIBS traverse_closed_loop)
target_compile_definitions(controller_budget PRIVATE TRAVERSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
