# Tests of the SP2 node (paper section 3.2): terrain models learnt from labelled points and contact.
traverse_add_test(sp2_node_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/sp2_node_test.cpp
                  LIBS traverse_sp2_node LABELS perception TIMEOUT 120)
