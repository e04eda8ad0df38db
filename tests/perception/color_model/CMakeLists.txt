# SP1 colour-model classifier tests (docs/color-model.md; paper section 3.1.2). OpenCV-free: they
# run on every board. The files test reads the a priori models in config/color_models/.
traverse_add_test(color_geometry_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/color_geometry_test.cpp
                  LIBS traverse_color_model LABELS perception TIMEOUT 120)
traverse_add_test(color_classifier_test
                  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/color_classifier_test.cpp
                  LIBS traverse_color_model LABELS perception TIMEOUT 300)
target_compile_definitions(color_classifier_test PRIVATE TRAVERSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
traverse_add_test(color_files_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/color_files_test.cpp
                  LIBS traverse_color_model LABELS perception TIMEOUT 120)
target_compile_definitions(color_files_test PRIVATE TRAVERSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
