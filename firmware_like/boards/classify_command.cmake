# `traverse classify` (docs/color-model.md): the SP1 colour classifier on one image, drawn as an
# overlay PNG. Host builds only read images (OpenCV); board builds say so and exit 1.
traverse_add_library(traverse_classify_command
                     SOURCES ${CMAKE_CURRENT_LIST_DIR}/classify_command.cpp
                     LIBS traverse_color_model)
if(NOT CMAKE_CROSSCOMPILING)
  find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
  target_link_libraries(traverse_classify_command PRIVATE opencv_core opencv_imgproc
                        opencv_imgcodecs)
  target_compile_definitions(traverse_classify_command PRIVATE TRAVERSE_CLASSIFY_OPENCV=1)
endif()
