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

# Accuracy on rendered simulator frames against the renderer's labels: the simulator is host-only.
if(NOT CMAKE_CROSSCOMPILING)
  traverse_add_test(color_sim_accuracy_test
                    SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/color_sim_accuracy_test.cpp
                    LIBS traverse_color_model traverse_sim_camera traverse_sim_course LABELS perception sim
                         TIMEOUT 120)
  target_compile_definitions(color_sim_accuracy_test
                             PRIVATE TRAVERSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
