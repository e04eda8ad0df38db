# UDP socket and channel bridge tests, over loopback only (127.0.0.1, ephemeral ports).
traverse_add_test(udp_socket_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/udp_socket_test.cpp
                  LIBS traverse_udp TIMEOUT 60)
traverse_add_test(channel_bridge_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/channel_bridge_test.cpp
                  LIBS traverse_udp TIMEOUT 120)
traverse_add_test(bridge_link_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/bridge_link_test.cpp
                  LIBS traverse_udp TIMEOUT 60)
traverse_add_test(bridge_auth_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/bridge_auth_test.cpp
                  LIBS traverse_udp TIMEOUT 60)
