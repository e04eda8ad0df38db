# Tests of the SP1 node (paper section 3.1; DESIGN.md sections 1 and 3), in lockstep on synthetic
# stereo pairs: cost cells, labelled points, the colour stage, the operator's image and the
# recorder's raw pairs.
traverse_add_test(sp1_node_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/sp1_node_test.cpp
                  LIBS traverse_sp1_node LABELS perception TIMEOUT 300)
traverse_add_test(sp1_points_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/sp1_points_test.cpp
                  LIBS traverse_sp1_node LABELS perception TIMEOUT 300)
traverse_add_test(sp1_colour_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/sp1_colour_test.cpp
                  LIBS traverse_sp1_colour LABELS perception TIMEOUT 300)
traverse_add_test(sp1_pose_at_time_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/pose_at_time_test.cpp
                  LIBS traverse_sp1_node LABELS perception TIMEOUT 60)
traverse_add_test(sp1_image_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/sp1_image_test.cpp
                  LIBS traverse_sp1_node LABELS perception TIMEOUT 120)
traverse_add_test(sp1_pair_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/sp1_pair_test.cpp
                  LIBS traverse_sp1_node LABELS perception TIMEOUT 120)
