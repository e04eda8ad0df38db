# Tests of sim/, one subfolder per module.
traverse_add_subdirectories()
