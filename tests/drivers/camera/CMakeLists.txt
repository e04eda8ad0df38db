# Camera driver tests. All OpenCV-free; they run on every board (aarch64 and armhf under qemu too).
traverse_add_test(camera_frame_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/frame_test.cpp
                  LIBS traverse_camera_frame TIMEOUT 60)
traverse_add_test(camera_pnm_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/pnm_test.cpp
                  LIBS traverse_camera_pnm TIMEOUT 60)
traverse_add_test(camera_recorded_source_test
                  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/recorded_source_test.cpp
                  LIBS traverse_camera_recorded TIMEOUT 120)
# Writer and reader over a real POSIX segment, a writer thread racing the reader included.
traverse_add_test(camera_shm_source_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/shm_source_test.cpp
                  LIBS traverse_camera_shm LABELS concurrency TIMEOUT 60)

# The capture thread's handoff, reopening with backoff and allocation-free loop; against a scripted
# source and against real shared-memory frames whose writer stops and comes back.
traverse_add_test(camera_capture_thread_test
                  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/capture_thread_test.cpp
                  LIBS traverse_camera_capture traverse_camera_shm LABELS concurrency TIMEOUT 120)
# The V4L2 streaming source against a model of the kernel's queue (fake_v4l2.hpp), and through the
# capture thread while a camera is unplugged and plugged in again.
traverse_add_test(camera_v4l2_stream_test
                  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/v4l2_stream_source_test.cpp
                  LIBS traverse_camera_v4l2_stream traverse_camera_capture LABELS concurrency
                  TIMEOUT 120)
