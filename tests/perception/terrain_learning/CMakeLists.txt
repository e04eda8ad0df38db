# SP2 terrain-learning tests (docs/terrain-learning.md; paper section 3.2): feature binning and
# distances worked out by hand, models and experience on synthetic labelled points, the saved
# models file, and the config file.
traverse_add_test(terrain_features_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/terrain_features_test.cpp
                  LIBS traverse_terrain_learning LABELS perception TIMEOUT 60)
traverse_add_test(terrain_learner_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/terrain_learner_test.cpp
                  LIBS traverse_terrain_learning LABELS perception TIMEOUT 120)
traverse_add_test(terrain_config_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/terrain_config_test.cpp
                  LIBS traverse_terrain_learning LABELS perception TIMEOUT 60)
target_compile_definitions(terrain_config_test PRIVATE TRAVERSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
