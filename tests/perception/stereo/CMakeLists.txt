# SP1 stereo tests (docs/stereo.md). The matcher, reprojection and config tests are OpenCV-free
# and run on every board; the rectifier and Middlebury tests need OpenCV and are host-only. The
# fixtures (tests/fixtures/stereo, README there) are copied from opencv-doc's sample data.
traverse_add_test(stereo_matcher_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/disparity_matcher_test.cpp
                  LIBS traverse_stereo_matcher LABELS perception TIMEOUT 300)
traverse_add_test(stereo_sgm_matcher_test
                  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/sgm_matcher_test.cpp
                  LIBS traverse_stereo_matcher LABELS perception TIMEOUT 300)
traverse_add_test(stereo_sad_simd_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/sad_simd_test.cpp
                  LIBS traverse_stereo_matcher LABELS perception TIMEOUT 60)
traverse_add_test(stereo_reprojection_test
                  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/reprojection_test.cpp
                  LIBS traverse_stereo_reprojection LABELS perception TIMEOUT 60)
traverse_add_test(stereo_config_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/stereo_config_test.cpp
                  LIBS traverse_stereo_config LABELS perception TIMEOUT 60)
target_compile_definitions(stereo_config_test PRIVATE TRAVERSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

if(NOT CMAKE_CROSSCOMPILING)
  find_package(OpenCV REQUIRED COMPONENTS core imgproc calib3d imgcodecs)
  traverse_add_test(stereo_rectifier_test
                    SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/stereo_rectifier_test.cpp
                    LIBS traverse_stereo_rectifier opencv_core opencv_imgproc opencv_calib3d
                         opencv_imgcodecs
                    LABELS perception TIMEOUT 120)
  target_compile_definitions(stereo_rectifier_test
                             PRIVATE TRAVERSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  traverse_add_test(stereo_middlebury_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/middlebury_test.cpp
                    LIBS traverse_stereo_matcher opencv_core opencv_imgproc opencv_imgcodecs
                         opencv_calib3d
                    LABELS perception TIMEOUT 120)
  target_compile_definitions(stereo_middlebury_test
                             PRIVATE TRAVERSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  traverse_add_test(stereo_flat_ground_test
                    SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/flat_ground_test.cpp
                    LIBS traverse_obstacles traverse_stereo_reprojection traverse_sim_camera
                    LABELS perception sim TIMEOUT 300)
  target_compile_definitions(stereo_flat_ground_test
                             PRIVATE TRAVERSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
