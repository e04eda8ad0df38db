traverse_add_test(node_test
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/node_test.cpp ${CMAKE_CURRENT_LIST_DIR}/supervisor_test.cpp
  LIBS traverse_rcs)
