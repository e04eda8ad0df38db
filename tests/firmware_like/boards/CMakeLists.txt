# Tests of the board images, one subfolder per image.
add_subdirectory(demo)
