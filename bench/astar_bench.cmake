# The BG2 A* planner against Boost Graph Library's astar_search on the same 201x201 grid graphs
# (same edge weights, same octile heuristic): equal costs checked, ratios, p99 (docs/planner.md).
find_package(Boost REQUIRED)
traverse_add_executable(astar_bench SOURCES ${CMAKE_CURRENT_LIST_DIR}/astar_bench.cpp
                        LIBS traverse_astar Boost::headers benchmark::benchmark)
