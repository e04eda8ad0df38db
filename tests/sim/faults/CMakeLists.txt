# Tests of traverse-sim's fault injection (docs/faults.md): the --fault schedule and the
# gps-jump's NMEA rewrite through the GPS driver's own parser.
traverse_add_test(sim_faults_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/fault_schedule_test.cpp
                  LIBS traverse_sim_faults traverse_sim_sensors traverse_nmea LABELS sim TIMEOUT 60)
