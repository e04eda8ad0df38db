# `traverse stereo` (docs/sp1-nodes.md): the SP1 matcher, StereoBM or StereoSGBM on an image pair
# to a PFM disparity. Host builds only read images (OpenCV); board builds say so and exit 1.
traverse_add_library(traverse_stereo_command SOURCES ${CMAKE_CURRENT_LIST_DIR}/stereo_command.cpp
                     LIBS traverse_stereo_matcher)
if(NOT CMAKE_CROSSCOMPILING)
  find_package(OpenCV REQUIRED COMPONENTS core imgproc calib3d imgcodecs)
  target_link_libraries(traverse_stereo_command PRIVATE traverse_stereo_rectifier opencv_core
                        opencv_imgproc opencv_calib3d opencv_imgcodecs)
  target_compile_definitions(traverse_stereo_command PRIVATE TRAVERSE_STEREO_OPENCV=1)
endif()
