# SP1 stereo (paper section 3.1.1; DESIGN.md sections 1 and 3; docs/stereo.md). The matcher, the
# reprojection and the config loader are OpenCV-free and build for every board. Rectification
# needs OpenCV, which only host builds have (drivers/camera's pattern).
traverse_add_library(traverse_stereo_matcher
                     SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/disparity_matcher.cpp
                             ${CMAKE_CURRENT_SOURCE_DIR}/sgm_matcher.cpp)
# x86-64: the semi-global matcher's AVX2 kernels, chosen at run time when the CPU has AVX2 (the
# rest of the build stays at the SSE2 baseline). The boards use the NEON / plain kernels.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
  target_sources(traverse_stereo_matcher PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/sgm_avx2.cpp)
  set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/sgm_avx2.cpp PROPERTIES COMPILE_OPTIONS
                                                                                  -mavx2)
  target_compile_definitions(traverse_stereo_matcher PRIVATE TRAVERSE_SGM_AVX2=1)
endif()
traverse_add_library(traverse_stereo_reprojection
                     SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/reprojection.cpp
                     LIBS traverse_stereo_matcher)
traverse_add_library(traverse_stereo_config SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/stereo_config.cpp
                     LIBS traverse_stereo_matcher traverse_stereo_reprojection traverse_rcs_config)

if(NOT CMAKE_CROSSCOMPILING)
  find_package(OpenCV REQUIRED COMPONENTS core imgproc calib3d imgcodecs)
  traverse_add_library(traverse_stereo_rectifier
                       SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/stereo_rectifier.cpp
                       LIBS traverse_stereo_matcher traverse_stereo_reprojection traverse_rcs_config)
  target_link_libraries(traverse_stereo_rectifier PRIVATE opencv_core opencv_imgproc opencv_calib3d)
endif()
