# Tests of the serial port (on a pseudo-terminal pair), the NMEA parser (gpsd's known answers in
# tests/fixtures/nmea).
traverse_add_test(nmea_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/nmea_test.cpp LIBS traverse_nmea
                  TIMEOUT 60)
target_compile_definitions(nmea_test PRIVATE TRAVERSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
traverse_add_test(serial_port_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/serial_port_test.cpp
                  LIBS traverse_serial TIMEOUT 60)
traverse_add_test(mock_gps_imu_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/mock_gps_imu_test.cpp
                  ${CMAKE_CURRENT_SOURCE_DIR}/mock_peers.cpp
                  LIBS traverse_serial traverse_nmea traverse_imu TIMEOUT 60)
target_compile_definitions(mock_gps_imu_test PRIVATE TRAVERSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
