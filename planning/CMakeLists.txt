# Behaviour generation (DESIGN.md sections 1 and 7). Each subfolder with a CMakeLists.txt is one
# module.
traverse_add_subdirectories()
