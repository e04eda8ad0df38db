# Camera frame sources (DESIGN.md section 5; docs/camera.md). All OpenCV-free and built for every
# board: the interface, the frame ring, the recorded-directory index, the PNM reader/writer, the
# recorded source, the shared-memory source and writer, the V4L2 streaming source and the capture
# thread.
traverse_add_library(
  traverse_camera_frame
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/frame.cpp ${CMAKE_CURRENT_SOURCE_DIR}/frame_source.cpp
          ${CMAKE_CURRENT_SOURCE_DIR}/recorded_index.cpp
  LIBS traverse_rcs_base)
# Binary PGM/PPM: the recorded-frame format, read by the recorded source, written by the
# simulator and recorders.
traverse_add_library(traverse_camera_pnm SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/pnm.cpp
                     LIBS traverse_camera_frame)
traverse_add_library(traverse_camera_recorded
                     SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/recorded_source.cpp
                     LIBS traverse_camera_pnm)
# Frames across a process boundary in POSIX shared memory: the writer (the real-time simulator,
# a recorder) and the reading frame source. OpenCV-free: the boards' controllers read it.
traverse_add_library(
  traverse_camera_shm
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/shm_frame_layout.cpp
          ${CMAKE_CURRENT_SOURCE_DIR}/shm_frame_writer.cpp ${CMAKE_CURRENT_SOURCE_DIR}/shm_source.cpp
  LIBS traverse_camera_frame traverse_rcs_channel)

# The boards' live source: V4L2 mmap streaming through the raw ioctls, behind V4l2Device so the
# tests run against a model of the kernel's queue; YUYV and GREY converted in our own code.
traverse_add_library(
  traverse_camera_v4l2_stream
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/v4l2_device.cpp ${CMAKE_CURRENT_SOURCE_DIR}/yuyv.cpp
          ${CMAKE_CURRENT_SOURCE_DIR}/v4l2_stream_source.cpp
  LIBS traverse_camera_frame traverse_rcs_executive)
# Capture in a thread per eye: any frame source behind a triple-buffer handoff, with reopening
# after a loss (capture_thread.hpp). OpenCV-free.
traverse_add_library(traverse_camera_capture
                     SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/capture_thread.cpp
                     LIBS traverse_camera_frame traverse_rcs_executive traverse_rcs_thread_start Threads::Threads)

