# Tests of the BG2 route memory (DESIGN.md section 7): recording, cleaning, saving, rasterising.
traverse_add_test(route_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/route_test.cpp
                  LIBS traverse_route LABELS planning TIMEOUT 120)
