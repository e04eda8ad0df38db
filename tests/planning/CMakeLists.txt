# Tests of the planning modules, one subfolder per module, mirroring planning/.
traverse_add_subdirectories()
