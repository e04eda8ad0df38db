# Scrolling grid vs a copying scroll (costmap_2d's updateOrigin), frame insertion and fusion of
# the real map cell (ratios and ns per point/cell printed at the end).
traverse_add_executable(grid_bench SOURCES ${CMAKE_CURRENT_LIST_DIR}/grid_bench.cpp
                        LIBS traverse_map_cells benchmark::benchmark)
