#SP1 rectification on the boards(paper section 3.1.1; DESIGN.md section 3; docs / stereo.md
#"Rectification on the boards") : the OpenCV calibration file read by our own parser, Bouguet's
#rectification and the fixed - point maps at start - up, and MapRectifyStage behind RectifyStage.
#OpenCV - free(Eigen is header - only), so it builds for every board.
find_package(Eigen3 REQUIRED NO_MODULE)
    traverse_add_library(traverse_rectify SOURCES ${CMAKE_CURRENT_SOURCE_DIR} /
                         stereo_calibration.cpp ${CMAKE_CURRENT_SOURCE_DIR} /
                         stereo_rectification.cpp ${CMAKE_CURRENT_SOURCE_DIR} /
                         map_rectify_stage.cpp LIBS traverse_stereo_matcher
                             traverse_stereo_reprojection traverse_rcs_config Eigen3::Eigen)
