# Tests of the simulated sensors (DESIGN.md sections 5 and 8): the drive base over a CAN
# socketpair decoded with the DBC codec, GPS NMEA through the driver's parser back to world x/y,
# IMU frames through the driver's parser, bit-for-bit repeatability, no allocation per step.
traverse_add_test(sim_sensors_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/drive_base_sim_test.cpp
                  ${CMAKE_CURRENT_SOURCE_DIR}/gps_imu_test.cpp
                  LIBS traverse_sim_sensors LABELS sim TIMEOUT 300)
target_compile_definitions(sim_sensors_test PRIVATE TRAVERSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
