# Tests of the BG2 waypoint generator (DESIGN.md section 7): exact resampling, path pricing, the
# choice between planner path and route on crafted maps, and the 5 Hz replan limit in virtual time.
traverse_add_test(waypoint_generator_test
                  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/waypoint_generator_test.cpp
                  LIBS traverse_waypoints LABELS planning TIMEOUT 120)
traverse_add_test(replan_policy_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/replan_policy_test.cpp
                  LIBS traverse_waypoints LABELS planning TIMEOUT 120)
