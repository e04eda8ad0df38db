# SP1 colour-model classifier (paper section 3.1.2; DESIGN.md sections 1 and 3;
# docs/color-model.md). OpenCV-free: builds and runs on every board.
traverse_add_library(
  traverse_color_model
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/colour_histogram.cpp
          ${CMAKE_CURRENT_SOURCE_DIR}/ground_projection.cpp
          ${CMAKE_CURRENT_SOURCE_DIR}/image_reduce.cpp ${CMAKE_CURRENT_SOURCE_DIR}/model_set.cpp
          ${CMAKE_CURRENT_SOURCE_DIR}/colour_model_config.cpp
          ${CMAKE_CURRENT_SOURCE_DIR}/colour_classifier.cpp
  LIBS traverse_msg traverse_rcs_saved_file traverse_rcs_config traverse_rcs_wire)
