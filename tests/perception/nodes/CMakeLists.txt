# Tests of the SP1 and SPc nodes (paper section 3.1; DESIGN.md sections 1 and 3), in lockstep on
# synthetic stereo pairs and vehicle status.
traverse_add_test(sp1_node_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/sp1_node_test.cpp
                  LIBS traverse_sp1_node LABELS perception TIMEOUT 300)
traverse_add_test(sp1_points_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/sp1_points_test.cpp
                  LIBS traverse_sp1_node LABELS perception TIMEOUT 300)
traverse_add_test(spc_node_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/spc_node_test.cpp
                  LIBS traverse_spc_node LABELS perception TIMEOUT 60)

# `traverse stereo` reads images through OpenCV: host builds only.
if(NOT CMAKE_CROSSCOMPILING)
  traverse_add_test(stereo_command_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/stereo_command_test.cpp
                    LIBS traverse_stereo_command traverse_camera_pnm LABELS perception TIMEOUT 120)
  set(aloe ${PROJECT_SOURCE_DIR}/tests/fixtures/stereo)
  traverse_add_program_test(traverse_stereo_aloe_pfm TARGET traverse EXIT 0 TIMEOUT 300
    ARGS stereo --left ${aloe}/aloeL.jpg --right ${aloe}/aloeR.jpg --num-disp 128 --block 9
         --out ${CMAKE_CURRENT_BINARY_DIR}/aloe.pfm
    OUTPUT "aloe\\.pfm: Pf 1282x1110, matcher ours, 128 disparities")
  set_tests_properties(traverse_stereo_aloe_pfm PROPERTIES FIXTURES_SETUP aloe_pfm)
  add_test(NAME traverse_stereo_aloe_pfm_file
           COMMAND ${CMAKE_COMMAND} -DFILE=${CMAKE_CURRENT_BINARY_DIR}/aloe.pfm -DWIDTH=1282
                   -DHEIGHT=1110 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_pfm.cmake)
  set_tests_properties(traverse_stereo_aloe_pfm_file PROPERTIES FIXTURES_REQUIRED aloe_pfm)
  traverse_add_program_test(traverse_stereo_missing_file TARGET traverse EXIT 1
    ARGS stereo --left ${aloe}/no_such_left.png --right ${aloe}/aloeR.jpg
         --out ${CMAKE_CURRENT_BINARY_DIR}/none.pfm
    OUTPUT "no_such_left\\.png")
else()
  # Board builds have no OpenCV to read images with: a clear error, exit 1.
  traverse_add_program_test(traverse_stereo_board_refuses TARGET traverse EXIT 1
    ARGS stereo --left l.png --right r.png --out d.pfm OUTPUT "host build")
endif()

traverse_add_test(sp1_colour_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/sp1_colour_test.cpp
                  LIBS traverse_sp1_colour LABELS perception TIMEOUT 300)
traverse_add_test(sp2_node_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/sp2_node_test.cpp
                  LIBS traverse_sp2_node LABELS perception TIMEOUT 120)
