# The simulator's stereo cameras (DESIGN.md sections 5 and 8; docs/simulator.md "Cameras"): the
# two-eye rig and its config, the ray-cast renderer, the FrameSource the controller reads, and the
# calibration writer (the only part that needs OpenCV), and a recorder writing the recorded
# source's directory format. Host only.
find_package(OpenCV REQUIRED COMPONENTS core)
traverse_add_library(
  traverse_sim_camera
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/camera_rig.cpp ${CMAKE_CURRENT_SOURCE_DIR}/stereo_renderer.cpp
          ${CMAKE_CURRENT_SOURCE_DIR}/sim_frame_source.cpp
          ${CMAKE_CURRENT_SOURCE_DIR}/calibration_writer.cpp
          ${CMAKE_CURRENT_SOURCE_DIR}/frame_recorder.cpp
  LIBS traverse_sim_world traverse_sim_vehicle traverse_camera_frame traverse_camera_pnm
       traverse_rcs_config)
target_link_libraries(traverse_sim_camera PRIVATE opencv_core)
# A planar chessboard seen by the rig at known poses, for calibrating with known truth
# (`traverse calibrate stereo`'s test; docs/stereo.md). No OpenCV.
traverse_add_library(traverse_sim_chessboard
                     SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/chessboard_renderer.cpp
                     LIBS traverse_sim_camera)
