# Serial devices (DESIGN.md section 5): the termios port with reconnect (traverse_serial) and the
# NMEA 0183 parser and writer (traverse_nmea).
traverse_add_library(traverse_serial SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/serial_port.cpp
                     LIBS traverse_rcs_containers)
# The relay thread that keeps a port open for the POSE node (the vehicle image).
traverse_add_library(traverse_serial_relay SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/serial_relay.cpp
                     LIBS traverse_serial traverse_rcs)
traverse_add_library(traverse_nmea SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/nmea.cpp
                     ${CMAKE_CURRENT_SOURCE_DIR}/nmea_writer.cpp)
