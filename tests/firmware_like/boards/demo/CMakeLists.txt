# The demo board end to end: lockstep repeatability, the handshake through the supervisor, zero
# allocations over whole board cycles, config mistakes as the user sees them.
traverse_add_test(demo_board_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/demo_board_test.cpp
                  LIBS traverse_demo_board TIMEOUT 120)
target_compile_definitions(demo_board_test PRIVATE TRAVERSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
