# Tests of the BG2 A* planner (DESIGN.md section 7): against a brute-force Dijkstra on random
# grids, against the Moving AI benchmark's published optimal lengths, and the `traverse plan` tool.
traverse_add_test(grid_astar_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/grid_astar_test.cpp
                  LIBS traverse_astar LABELS planning TIMEOUT 120)
traverse_add_test(movingai_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/movingai_test.cpp
                  LIBS traverse_movingai LABELS planning TIMEOUT 120)
target_compile_definitions(movingai_test PRIVATE TRAVERSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# `traverse plan` as a user runs it: the CSV header and known rows (the published lengths), a
# single problem, damaged and missing files reported with file and line.
set(movingai ${PROJECT_SOURCE_DIR}/tests/fixtures/movingai)
traverse_add_program_test(traverse_plan_arena TARGET traverse EXIT 0
  ARGS plan --map ${movingai}/arena.map --scen ${movingai}/arena.map.scen
  OUTPUT "^problem,start_x,start_y,goal_x,goal_y,length,expansions,micros.0,1,11,1,12,1,[0-9]+,[0-9]+.1,1,12,1,10,2,[0-9]+,[0-9]+.2,1,13,4,12,3.41421,[0-9]+,[0-9]+.*159,")
traverse_add_program_test(traverse_plan_den312d TARGET traverse EXIT 0
  ARGS plan --map ${movingai}/den312d.map --scen ${movingai}/den312d.map.scen
  OUTPUT "319,60,12,63,76,125.971,[0-9]+,[0-9]+")
traverse_add_program_test(traverse_plan_one_problem TARGET traverse EXIT 0
  ARGS plan --map ${movingai}/den312d.map --start 60,12 --goal 61,78
  OUTPUT "micros.0,60,12,61,78,124.799,[0-9]+,[0-9]+")
traverse_add_program_test(traverse_plan_bad_map TARGET traverse EXIT 1
  ARGS plan --map ${CMAKE_CURRENT_SOURCE_DIR}/bad_row.map --scen ${movingai}/arena.map.scen
  OUTPUT "bad_row.map:6: row has 3 characters, expected 4")
traverse_add_program_test(traverse_plan_bad_scen TARGET traverse EXIT 1
  ARGS plan --map ${movingai}/den312d.map --scen ${movingai}/arena.map.scen
  OUTPUT "arena.map.scen:2: problem is for a 49x49 map, the map is 65x81")
traverse_add_program_test(traverse_plan_missing_map TARGET traverse EXIT 1
  ARGS plan --map ${CMAKE_CURRENT_SOURCE_DIR}/no_such.map --start 0,0 --goal 1,1
  OUTPUT "no_such.map:0: cannot open file")
traverse_add_program_test(traverse_plan_bad_cell TARGET traverse EXIT 1
  ARGS plan --map ${movingai}/arena.map --start 1x11 --goal 1,12
  OUTPUT "--start .1x11.: expected X,Y")
# Cost image: a lethal wall (255) down column 8 with a gap in the last row; by hand the path is
# 7 diagonals and 8 straight steps to (7,15), then 8 straight: 16 + 7*sqrt(2) = 25.8995.
if(NOT CMAKE_CROSSCOMPILING)
  traverse_add_program_test(traverse_plan_grid TARGET traverse EXIT 0
    ARGS plan --grid ${CMAKE_CURRENT_SOURCE_DIR}/wall_16.png --start 0,0 --goal 15,15
         --out ${CMAKE_CURRENT_BINARY_DIR}/wall_16_path.png
    OUTPUT "micros.0,0,0,15,15,25.8995,[0-9]+,[0-9]+")
  traverse_add_program_test(traverse_plan_grid_not_image TARGET traverse EXIT 1
    ARGS plan --grid ${CMAKE_CURRENT_SOURCE_DIR}/not_an_image.png --start 0,0 --goal 1,1
    OUTPUT "not_an_image.png: cannot read the image")
else()
  traverse_add_program_test(traverse_plan_grid_board TARGET traverse EXIT 1
    ARGS plan --grid ${CMAKE_CURRENT_SOURCE_DIR}/wall_16.png --start 0,0 --goal 15,15
    OUTPUT "needs OpenCV, which this board build does not have")
endif()
