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

# `traverse classify` reads images through OpenCV: host builds only.
if(NOT CMAKE_CROSSCOMPILING)
  find_package(OpenCV REQUIRED COMPONENTS core imgcodecs)
  traverse_add_test(classify_command_test
                    SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/classify_command_test.cpp
                    LIBS traverse_classify_command opencv_imgcodecs opencv_core LABELS perception
                         TIMEOUT 120)
  target_compile_definitions(classify_command_test
                             PRIVATE TRAVERSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  set(colour_fixtures ${PROJECT_SOURCE_DIR}/tests/fixtures/color)
  # Lower half grass, upper half sky: the lower 48 reduced rows are ground, the rest background.
  traverse_add_program_test(traverse_classify_half_grass TARGET traverse EXIT 0
    ARGS classify --image ${colour_fixtures}/grass_lower_half.png
         --config ${PROJECT_SOURCE_DIR}/config/color_model.toml
         --out ${CMAKE_CURRENT_BINARY_DIR}/half_grass_overlay.png
    OUTPUT "half_grass_overlay\\.png: 256x192 classified at 128x96: ground 6144, background 6144, undecided 0 of 12288 pixels; models: 1 learned, priors mulch\\(ground\\),white_lime\\(ground\\),orange_fence\\(obstacle\\)")
  traverse_add_program_test(traverse_classify_missing_file TARGET traverse EXIT 1
    ARGS classify --image ${colour_fixtures}/no_such_image.png
         --out ${CMAKE_CURRENT_BINARY_DIR}/none.png
    OUTPUT "no_such_image\\.png: no such file")
  traverse_add_program_test(traverse_classify_help TARGET traverse EXIT 0 ARGS classify --help
    OUTPUT "--image.*--models.*--out")
else()
  traverse_add_program_test(traverse_classify_board_refuses TARGET traverse EXIT 1
    ARGS classify --image i.png --out o.png OUTPUT "host build")
endif()

# Accuracy on rendered simulator frames against the renderer's labels: the simulator is host-only.
if(NOT CMAKE_CROSSCOMPILING)
  traverse_add_test(color_sim_accuracy_test
                    SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/color_sim_accuracy_test.cpp
                    LIBS traverse_color_model traverse_sim_camera traverse_sim_course LABELS perception sim
                         TIMEOUT 120)
  target_compile_definitions(color_sim_accuracy_test
                             PRIVATE TRAVERSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
