# SocketCAN driver, latest-wins transmit queue and the candump log format (DESIGN.md section 5).
traverse_add_library(traverse_can
  SOURCES can_frame.cpp can_socket.cpp can_tx_queue.cpp candump.cpp
  LIBS traverse_rcs_base traverse_rcs_containers traverse_rcs_executive)
