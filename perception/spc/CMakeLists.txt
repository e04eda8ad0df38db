# SPc contact (paper section 3.1; docs/contact.md): the node that binds the contact detector to the
# vehicle status, channels and a rate.
traverse_add_library(traverse_spc_node SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/spc_node.cpp
                     LIBS traverse_rcs_node traverse_msg traverse_contact)
