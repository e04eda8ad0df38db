# The operator station (docs/ocu.md; DESIGN.md section 9): `traverse-ocu`, a host process of its
# own beside the vehicle image, never inside the control loop. Host only (never cross-built): it
# allocates freely and uses civetweb, nlohmann-json, OpenCV (JPEG) and libsodium.
# Debian's civetweb CMake package names a /usr/bin/civetweb it does not ship: find the library.
find_library(CIVETWEB_LIBRARY civetweb REQUIRED)
find_path(CIVETWEB_INCLUDE_DIR civetweb.h REQUIRED)
add_library(traverse_civetweb INTERFACE)
target_link_libraries(traverse_civetweb INTERFACE ${CIVETWEB_LIBRARY})
target_include_directories(traverse_civetweb SYSTEM INTERFACE ${CIVETWEB_INCLUDE_DIR})
find_package(nlohmann_json REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)

# The Foxglove protocol, the schemas, the channel taps and the server, as a library the tests
# link too.
traverse_add_library(traverse_ocu
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/foxglove_protocol.cpp
          ${CMAKE_CURRENT_SOURCE_DIR}/message_catalog.cpp
          ${CMAKE_CURRENT_SOURCE_DIR}/keygen.cpp
          ${CMAKE_CURRENT_SOURCE_DIR}/parameters.cpp
          ${CMAKE_CURRENT_SOURCE_DIR}/server.cpp
          ${CMAKE_CURRENT_SOURCE_DIR}/station.cpp
          ${CMAKE_CURRENT_SOURCE_DIR}/vehicle_link.cpp
          ${CMAKE_CURRENT_SOURCE_DIR}/well_known.cpp
  LIBS traverse_vehicle_image traverse_msg_schema traverse_rcs nlohmann_json::nlohmann_json
       traverse_civetweb opencv_core opencv_imgproc opencv_imgcodecs
       Threads::Threads)

traverse_add_executable(traverse-ocu SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/traverse_ocu_main.cpp
                        LIBS traverse_ocu)
target_compile_definitions(traverse-ocu PRIVATE TRAVERSE_OCU_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
