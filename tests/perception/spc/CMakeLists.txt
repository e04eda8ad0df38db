# Tests of the SPc node (paper section 3.1): contact cells and events from the vehicle status.
traverse_add_test(spc_node_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/spc_node_test.cpp
                  LIBS traverse_spc_node LABELS perception TIMEOUT 60)
