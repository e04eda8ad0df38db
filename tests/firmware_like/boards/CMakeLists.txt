# Tests of the board images, one subfolder per image.
add_subdirectory(demo)
add_subdirectory(vehicle)
