add_subdirectory(rcs)
