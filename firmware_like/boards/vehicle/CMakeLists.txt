# The vehicle image (docs/vehicle.md): `traverse-vehicle`, the controller board in real time
# against the devices a vehicle file names. Board code: built by the host and the cross presets,
# links no simulator and no OpenCV.
traverse_add_library(traverse_vehicle_image
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/vehicle_file.cpp ${CMAKE_CURRENT_SOURCE_DIR}/vehicle_image.cpp
          ${CMAKE_CURRENT_SOURCE_DIR}/fault_reports.cpp
  LIBS traverse_controller_board traverse_serial_relay traverse_camera_shm traverse_camera_recorded traverse_camera_v4l2_stream
       traverse_camera_capture traverse_rectify traverse_can
       traverse_rcs)

# --version: the project version and the commit, regenerated at every build.
add_custom_target(traverse_version_header
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DVERSION=${PROJECT_VERSION}
          -DOUT=${CMAKE_CURRENT_BINARY_DIR}/generated/traverse_version.hpp
          -P ${PROJECT_SOURCE_DIR}/toolchain/cmake/write_version_header.cmake
  BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/generated/traverse_version.hpp
  COMMENT "traverse-vehicle: version header")

traverse_add_executable(traverse-vehicle
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/traverse_vehicle_main.cpp
  LIBS traverse_vehicle_image traverse_allocation_counter)
add_dependencies(traverse-vehicle traverse_version_header)
target_include_directories(traverse-vehicle PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
install(TARGETS traverse-vehicle RUNTIME DESTINATION bin)
