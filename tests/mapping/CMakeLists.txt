# Tests of the world-model modules, one subfolder per module, mirroring mapping/.
traverse_add_subdirectories()
