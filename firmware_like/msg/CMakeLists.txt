# The message catalog: fixed-size structs that cross module boundaries (header-only).
traverse_add_library(traverse_msg)
