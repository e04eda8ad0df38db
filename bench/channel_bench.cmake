# Channel write+read against a mutex-protected buffer (ratios printed at the end).
traverse_add_executable(channel_bench SOURCES ${CMAKE_CURRENT_LIST_DIR}/channel_bench.cpp
                        LIBS traverse_rcs_channel benchmark::benchmark)
