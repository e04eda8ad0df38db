# Tests of the SocketCAN driver and the candump format (DESIGN.md section 5). CAN runs over
# socketpair(AF_UNIX, SOCK_SEQPACKET) carrying struct can_frame: no vcan on the build machines.
traverse_add_test(can_frame_test SOURCES can_frame_test.cpp LIBS traverse_can LABELS drivers
                  TIMEOUT 60)
traverse_add_test(can_socket_test SOURCES can_socket_test.cpp can_tx_queue_test.cpp
                  LIBS traverse_can LABELS drivers TIMEOUT 60)
traverse_add_test(candump_test SOURCES candump_test.cpp LIBS traverse_can LABELS drivers
                  TIMEOUT 60)
