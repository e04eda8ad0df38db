# The operator gate (docs/security.md): checks every operator command before any node sees it.
# A plain algorithm: no channels, sockets or threads.
traverse_add_library(traverse_operator_gate SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/operator_gate.cpp
                     LIBS traverse_msg traverse_rcs_wire)
