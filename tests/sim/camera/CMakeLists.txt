# Tests of the simulator's stereo cameras (DESIGN.md sections 5 and 8; docs/simulator.md
# "Cameras"): rig geometry and config, rendering with known answers, the frame source, and the
# calibration file read back by perception/stereo's rectifier. The render-time benchmark is
# bench/sim_camera_bench.cpp.
traverse_add_test(sim_camera_rig_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/camera_rig_test.cpp
                  LIBS traverse_sim_camera LABELS sim TIMEOUT 60)
target_compile_definitions(sim_camera_rig_test PRIVATE TRAVERSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
traverse_add_test(sim_stereo_renderer_test
                  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/stereo_renderer_test.cpp
                  LIBS traverse_sim_camera traverse_sim_course traverse_camera_recorded LABELS sim
                       TIMEOUT 300)
target_compile_definitions(sim_stereo_renderer_test
                           PRIVATE TRAVERSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
traverse_add_test(sim_calibration_writer_test
                  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/calibration_writer_test.cpp
                  LIBS traverse_sim_camera traverse_stereo_rectifier LABELS sim TIMEOUT 300)
traverse_add_test(sim_chessboard_renderer_test
                  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/chessboard_renderer_test.cpp
                  LIBS traverse_sim_chessboard LABELS sim TIMEOUT 120)
