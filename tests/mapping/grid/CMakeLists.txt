# Tests of the scrolling grid (DESIGN.md section 6): against a copying reference, exact cases, and
# no allocations on scroll and writes.
traverse_add_test(scrolling_grid_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/scrolling_grid_test.cpp
                  LIBS traverse_scrolling_grid LABELS mapping TIMEOUT 120)
