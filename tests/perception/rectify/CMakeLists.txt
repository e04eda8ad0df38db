# Tests of the board rectifier (perception/rectify; docs/stereo.md "Rectification on the boards").
# rectify_test is OpenCV-free and runs on every board: the parser refusing damaged files with
# file:line, known answers on synthetic calibrations, the remap allocation-free. The host-only
# rectify_opencv_test holds the same code to cv::stereoRectify, cv::initUndistortRectifyMap and
# cv::remap on the fixture and simulator calibrations.
traverse_add_test(rectify_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/rectify_test.cpp
                  LIBS traverse_rectify LABELS perception TIMEOUT 120)
target_compile_definitions(rectify_test PRIVATE TRAVERSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

if(NOT CMAKE_CROSSCOMPILING)
  find_package(OpenCV REQUIRED COMPONENTS core imgproc calib3d imgcodecs)
  traverse_add_test(rectify_opencv_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/rectify_opencv_test.cpp
                    LIBS traverse_rectify traverse_stereo_rectifier traverse_sim_camera opencv_core
                         opencv_imgproc opencv_calib3d opencv_imgcodecs
                    LABELS perception TIMEOUT 120)
  target_compile_definitions(rectify_opencv_test PRIVATE TRAVERSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
# SP1 through MapRectifyStage on a distorted pair of the SP1 node test's scene (every board).
traverse_add_test(sp1_map_rectify_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/sp1_map_rectify_test.cpp
                  LIBS traverse_rectify traverse_sp1_node LABELS perception TIMEOUT 300)
