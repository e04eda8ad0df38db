# Sensory processing (DESIGN.md sections 1 and 3; paper section 3). Each subfolder with a CMakeLists.txt is one module.
traverse_add_subdirectories()
