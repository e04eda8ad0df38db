# IMU binary frame codec (DESIGN.md section 5; docs/imu-frame.md): encoder for the simulator,
# incremental parser for the serial driver.
traverse_add_library(traverse_imu SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/imu_frame.cpp
                     LIBS traverse_rcs_base)
