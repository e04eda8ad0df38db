# The vehicle image (docs/vehicle.md): its vehicle file and rate-group table as users write them.
traverse_add_test(vehicle_file_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/vehicle_file_test.cpp
                  LIBS traverse_vehicle_image)
target_compile_definitions(vehicle_file_test PRIVATE TRAVERSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
