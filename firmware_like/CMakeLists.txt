add_subdirectory(rcs)
add_subdirectory(msg)
add_subdirectory(record)
add_subdirectory(boards)
