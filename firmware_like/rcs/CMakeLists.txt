# The fixed-memory runtime kernel: containers, channels, config, wire encoding, nodes, executive.
file(GLOB traverse_rcs_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
traverse_add_library(traverse_rcs SOURCES ${traverse_rcs_sources} LIBS Threads::Threads rt)
# toml++ is used header-only, so the cross builds need no ARM build of it.
target_compile_definitions(traverse_rcs PUBLIC TOML_HEADER_ONLY=1)
