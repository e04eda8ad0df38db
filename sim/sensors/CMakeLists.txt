# Simulated sensors speaking the real protocols (DESIGN.md sections 5 and 8; docs/simulator.md):
# the drive base over CAN per config/vehicle.dbc, GPS as NMEA, the IMU's binary frames. The stereo
# cameras are rendered elsewhere. Host only.
traverse_add_library(
  traverse_sim_sensors
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/drive_base_sim.cpp ${CMAKE_CURRENT_SOURCE_DIR}/gps_sensor.cpp
          ${CMAKE_CURRENT_SOURCE_DIR}/imu_sensor.cpp
  LIBS traverse_sim_vehicle traverse_sim_course traverse_drive_base_peer traverse_vehicle_protocol
       traverse_can traverse_nmea traverse_imu)
