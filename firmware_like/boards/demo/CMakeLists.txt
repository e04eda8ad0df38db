# The demo board (docs/demo.md): an example of the kernel alone, a supervisor and three modules at
# 50, 10 and 5 Hz over local and shared-memory channels, and its command (`traverse demo`, `traverse
# watch`). Not part of the vehicle controller.
traverse_add_library(traverse_demo_board
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/demo_nodes.cpp ${CMAKE_CURRENT_SOURCE_DIR}/demo_board.cpp
          ${CMAKE_CURRENT_SOURCE_DIR}/hierarchy_table.cpp ${CMAKE_CURRENT_SOURCE_DIR}/demo_command.cpp
  LIBS traverse_rcs traverse_msg)
