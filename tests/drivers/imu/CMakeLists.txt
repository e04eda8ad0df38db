# IMU frame codec: CRC known answers, byte-exact frames, resynchronisation, zero allocations.
traverse_add_test(imu_frame_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/imu_frame_test.cpp
                  LIBS traverse_imu TIMEOUT 60)
