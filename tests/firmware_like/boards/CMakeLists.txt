# Tests of the board images, one subfolder per image.
add_subdirectory(demo)
add_subdirectory(vehicle)

# The board split at the controller board: which channels a board bridges.
traverse_add_test(controller_split_test
                  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/controller_split_test.cpp
                  LIBS traverse_controller_board TIMEOUT 60)
target_compile_definitions(controller_split_test PRIVATE TRAVERSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
