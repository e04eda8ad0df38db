# Tests of the remembered WM2 map (DESIGN.md section 6).
traverse_add_test(map_memory_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/map_memory_test.cpp
                  LIBS traverse_map_memory LABELS mapping TIMEOUT 120)
