# Camera frame sources (DESIGN.md section 5; docs/camera.md). The interface, the frame ring and the
# recorded-directory index are OpenCV-free and build everywhere. The OpenCV-based sources are
# host-only: the cross sysroots have no ARM OpenCV, and find_package would find the host's x86 one.
traverse_add_library(
  traverse_camera_frame
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/frame.cpp ${CMAKE_CURRENT_SOURCE_DIR}/frame_source.cpp
          ${CMAKE_CURRENT_SOURCE_DIR}/recorded_index.cpp
  LIBS traverse_rcs_base)

if(NOT CMAKE_CROSSCOMPILING)
  find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs videoio)
  traverse_add_library(traverse_camera_recorded
                       SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/recorded_source.cpp
                       LIBS traverse_camera_frame)
  target_link_libraries(traverse_camera_recorded PRIVATE opencv_core opencv_imgcodecs)
  traverse_add_library(traverse_camera_v4l2 SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/v4l2_source.cpp
                       LIBS traverse_camera_frame)
  target_link_libraries(traverse_camera_v4l2 PRIVATE opencv_core opencv_imgproc opencv_videoio)
endif()
