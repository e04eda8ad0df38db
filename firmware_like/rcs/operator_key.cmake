# The operator key file (docs/security.md, "The key file"): its reader, which the vehicle image
# and `traverse-ocu keygen` share, and the writer keygen calls. Start-up code only.
traverse_add_library(traverse_rcs_operator_key SOURCES ${CMAKE_CURRENT_LIST_DIR}/operator_key.cpp
                     LIBS traverse_rcs_config traverse_rcs_wire traverse::sodium)
list(APPEND TRAVERSE_RCS_PARTS traverse_rcs_operator_key)
