# Tests of the drivers, one subfolder per driver, mirroring drivers/.
traverse_add_subdirectories()
