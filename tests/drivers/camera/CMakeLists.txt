# Camera driver tests. frame_test is OpenCV-free and runs on every board; the source tests need
# OpenCV (to write the recording, and the sources themselves) and are host-only.
traverse_add_test(camera_frame_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/frame_test.cpp
                  LIBS traverse_camera_frame TIMEOUT 60)

if(NOT CMAKE_CROSSCOMPILING)
  find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs videoio)
  traverse_add_test(camera_recorded_source_test
                    SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/recorded_source_test.cpp
                    LIBS traverse_camera_recorded opencv_core opencv_imgproc opencv_imgcodecs
                    TIMEOUT 120)
  traverse_add_test(camera_v4l2_source_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/v4l2_source_test.cpp
                    LIBS traverse_camera_v4l2 TIMEOUT 60)
endif()
