# Tests of the board images, one subfolder per image.
add_subdirectory(demo)
add_subdirectory(vehicle)

# The board split at the controller board: which channels a board bridges.
traverse_add_test(controller_split_test
                  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/controller_split_test.cpp
                  LIBS traverse_controller_board TIMEOUT 60)
target_compile_definitions(controller_split_test PRIVATE TRAVERSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# What the operator station reads: the shipped placement shared by rcs::share_channels, read by a
# second store that attaches.
traverse_add_test(operator_shm_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/operator_shm_test.cpp
                  LIBS traverse_controller_board TIMEOUT 60)
target_compile_definitions(operator_shm_test PRIVATE TRAVERSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
