# Start-up configuration (the TOML reader every loader shares, the parameter descriptor tables,
# the channel placement file) and the wire encoding with
# CRC-32C for channels that leave the board (DESIGN.md section 4).
traverse_add_library(traverse_rcs_config SOURCES ${CMAKE_CURRENT_LIST_DIR}/config_file.cpp
                     ${CMAKE_CURRENT_LIST_DIR}/config_params.cpp
                     ${CMAKE_CURRENT_LIST_DIR}/channel_config.cpp
                     LIBS traverse_rcs_base)
# toml++ is header-only and heavy: only config_file.cpp includes it, and it reports parse
# errors as values (no exceptions cross into our code).
target_compile_definitions(traverse_rcs_config PRIVATE TOML_HEADER_ONLY=1 TOML_EXCEPTIONS=0)
list(APPEND TRAVERSE_RCS_PARTS traverse_rcs_config)

traverse_add_library(traverse_rcs_wire
                     SOURCES ${CMAKE_CURRENT_LIST_DIR}/wire.cpp ${CMAKE_CURRENT_LIST_DIR}/crc32c.cpp
                     LIBS traverse_rcs_base traverse::sodium)
list(APPEND TRAVERSE_RCS_PARTS traverse_rcs_wire)
