# The message catalog: fixed-size structs that cross module boundaries, the module verbs and the
# field metadata (header-only).
traverse_add_library(traverse_msg LIBS traverse_rcs_base)
# Schema text and JSON values from the field metadata, for the operator station and the recorder
# (start-up and host code: std::string).
traverse_add_library(traverse_msg_schema SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/schema_text.cpp
                     ${CMAKE_CURRENT_SOURCE_DIR}/json_value.cpp LIBS traverse_msg)
