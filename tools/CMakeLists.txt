# Host tools (DESIGN.md section 2): the `traverse` program with a subcommand per job, and the
# calibration and colour-prior programs. Host builds only: they read and write images with OpenCV
# and some drive the simulator; nothing here runs on a vehicle board.
find_package(OpenCV REQUIRED COMPONENTS core imgproc calib3d imgcodecs)
find_package(ZLIB REQUIRED)

# `traverse nmea` (docs/serial-nmea.md): a GPS log decoded, one fix per reporting cycle.
traverse_add_library(traverse_nmea_command SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/nmea_command.cpp
                     LIBS traverse_nmea)
# `traverse can decode` and `traverse can dump` (docs/can.md): candump logs and live frames
# through a DBC file.
traverse_add_library(traverse_can_commands
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/can_decode_command.cpp
          ${CMAKE_CURRENT_SOURCE_DIR}/can_dump_command.cpp
  LIBS traverse_vehicle_protocol traverse_can)
# Image files for the tools, refused unread when they are no regular file, too large or declare
# too many pixels (tools/image_file.hpp).
traverse_add_library(traverse_image_file SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/image_file.cpp
                     LIBS traverse_rcs_config)
target_link_libraries(traverse_image_file PUBLIC opencv_core opencv_imgcodecs)
# `traverse plan` (docs/planner.md): A* on Moving AI benchmarks and on cost images.
traverse_add_library(traverse_plan_command SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/plan_command.cpp
                     LIBS traverse_movingai traverse_cost_table traverse_image_file)
target_link_libraries(traverse_plan_command PRIVATE opencv_core opencv_imgproc opencv_imgcodecs)
# `traverse stereo` (docs/sp1-nodes.md): the SP1 matcher, StereoBM or StereoSGBM on an image pair
# to a PFM disparity.
traverse_add_library(traverse_stereo_command SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/stereo_command.cpp
                     LIBS traverse_stereo_matcher traverse_image_file)
target_link_libraries(traverse_stereo_command PRIVATE traverse_stereo_rectifier opencv_core
                      opencv_imgproc opencv_calib3d opencv_imgcodecs)
# `traverse classify` (docs/color-model.md): the SP1 colour classifier on one image, drawn as an
# overlay PNG.
traverse_add_library(traverse_classify_command
                     SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/classify_command.cpp
                     LIBS traverse_color_model traverse_image_file)
target_link_libraries(traverse_classify_command PRIVATE opencv_core opencv_imgproc
                      opencv_imgcodecs)
# `traverse calibrate stereo` (docs/stereo.md "Calibrating a stereo pair"): chessboard pairs to
# the OpenCV calibration file, read back through the boards' reader.
traverse_add_library(traverse_stereo_calibrate_command
                     SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/stereo_calibrate_command.cpp
                     LIBS traverse_rectify traverse_image_file)
target_link_libraries(traverse_stereo_calibrate_command PRIVATE opencv_core opencv_imgproc
                      opencv_calib3d opencv_imgcodecs)
# `traverse sim snapshot` (docs/simulator.md "Snapshots"): a course's camera images, ground truth,
# calibrations and overhead true cost at one moment.
traverse_add_library(traverse_sim_snapshot_command
                     SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/sim_snapshot_command.cpp
                     LIBS traverse_stereo_command)
target_link_libraries(traverse_sim_snapshot_command PRIVATE traverse_sim_camera
                      traverse_sim_course traverse_sim_vehicle traverse_sim_world opencv_core
                      opencv_imgproc opencv_imgcodecs ZLIB::ZLIB)
# So `--course smoke` finds config/courses/smoke.toml from a build folder too.
target_compile_definitions(traverse_sim_snapshot_command
                           PRIVATE TRAVERSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# `traverse`: the host program, one subcommand per job (run, course generate, sim snapshot, demo,
# watch, nmea, can, plan, stereo, calibrate stereo, classify).
# `traverse peek` (docs/vehicle.md "Shared memory for the operator station"): one shared channel of
# a running vehicle image, read from another process.
traverse_add_library(traverse_peek_command SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/vehicle_peek_command.cpp
                     LIBS traverse_vehicle_image)
# `traverse record-info` (docs/recording.md): a recording as our reader finds it.
traverse_add_library(traverse_record_info_command
                     SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/record_info_command.cpp
                     LIBS traverse_mcap traverse_msg_schema)
# `traverse replay` (docs/recording.md): a recording fed back to the controller board's nodes in
# lockstep, compared with what they wrote when recorded.
traverse_add_library(traverse_replay_command
                     SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/replay_command.cpp
                     LIBS traverse_controller_board traverse_recorder traverse_vehicle_image
                          traverse_operator_gate traverse_udp)
traverse_add_executable(traverse SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/traverse_main.cpp
  LIBS traverse_demo_board traverse_nmea_command traverse_can_commands traverse_plan_command
       traverse_stereo_command traverse_classify_command traverse_sim_snapshot_command
       traverse_run_command traverse_course_generate traverse_eval_command
       traverse_stereo_calibrate_command traverse_peek_command traverse_record_info_command
       traverse_replay_command)

# Writes the a priori model files of config/color_models/ from synthetic colour samples
# (docs/color-model.md has the command lines).
traverse_add_executable(traverse_color_prior SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/make_prior_main.cpp
                        LIBS traverse_color_model)
# The old command line of `traverse calibrate stereo`, kept for scripts that call it.
traverse_add_executable(traverse_stereo_calibrate
                        SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/stereo_calibrate_main.cpp
                        LIBS traverse_stereo_calibrate_command)
