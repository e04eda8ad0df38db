# Fault injection for the real-time simulator (issue 29 item 4, docs/faults.md): the schedule of
# --fault windows, and the gps-jump's NMEA rewrite. traverse-sim consults them; host only.
traverse_add_library(
  traverse_sim_faults
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/fault_schedule.cpp ${CMAKE_CURRENT_SOURCE_DIR}/nmea_shift.cpp
  LIBS traverse_sim_course)
