# Tests mirror the source folders. tests/support holds the allocation guard linked into every test.
add_subdirectory(support)
add_subdirectory(firmware_like)
add_subdirectory(drivers)
add_subdirectory(planning)
