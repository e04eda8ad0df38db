# `traverse plan` (docs/planner.md): the A* planner on Moving AI benchmarks everywhere, and on cost
# images with OpenCV in host builds only (the cross sysroots have no ARM OpenCV).
traverse_add_library(traverse_plan_command SOURCES ${CMAKE_CURRENT_LIST_DIR}/plan_command.cpp
                     LIBS traverse_movingai traverse_cost_table)
if(NOT CMAKE_CROSSCOMPILING)
  find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
  target_link_libraries(traverse_plan_command PRIVATE opencv_core opencv_imgproc opencv_imgcodecs)
  target_compile_definitions(traverse_plan_command PRIVATE TRAVERSE_PLAN_OPENCV=1)
endif()
