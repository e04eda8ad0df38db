# Channel tests: single-threaded semantics and the store; threads; two processes over shm.
traverse_add_test(channel_test SOURCES ${CMAKE_CURRENT_LIST_DIR}/channel_test.cpp
                  LIBS traverse_rcs_channel TIMEOUT 120)
traverse_add_test(channel_threads_test SOURCES ${CMAKE_CURRENT_LIST_DIR}/channel_threads_test.cpp
                  LIBS traverse_rcs_channel LABELS concurrency TIMEOUT 120)
traverse_add_test(channel_shm_process_test
                  SOURCES ${CMAKE_CURRENT_LIST_DIR}/channel_shm_process_test.cpp
                  LIBS traverse_rcs_channel LABELS concurrency TIMEOUT 120)
# The rule that shares a placement (rcs::share_channels) and a second store attaching to it.
traverse_add_test(share_channels_test SOURCES ${CMAKE_CURRENT_LIST_DIR}/share_channels_test.cpp
                  LIBS traverse_rcs_channel traverse_rcs_config TIMEOUT 60)
