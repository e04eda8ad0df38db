add_subdirectory(rcs)
add_subdirectory(msg)
add_subdirectory(boards)
