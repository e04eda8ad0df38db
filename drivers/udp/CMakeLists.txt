# UDP: non-blocking sockets and the channel bridge (DESIGN.md sections 4 and 5; docs/udp.md).
traverse_add_library(traverse_udp
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/udp_socket.cpp ${CMAKE_CURRENT_SOURCE_DIR}/channel_bridge.cpp
          ${CMAKE_CURRENT_SOURCE_DIR}/bridge_link.cpp
  LIBS traverse_rcs_channel traverse_rcs_wire)
