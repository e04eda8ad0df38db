# Tests of perception/, one subfolder per module.
traverse_add_subdirectories()
