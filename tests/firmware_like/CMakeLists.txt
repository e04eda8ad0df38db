add_subdirectory(rcs)
add_subdirectory(boards)
