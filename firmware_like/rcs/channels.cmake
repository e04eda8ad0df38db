# Channels, shared-memory segments and the channel store (DESIGN.md section 4; docs/channels.md).
traverse_add_library(traverse_rcs_channel
  SOURCES ${CMAKE_CURRENT_LIST_DIR}/channel.cpp
          ${CMAKE_CURRENT_LIST_DIR}/seqlock_words.cpp
          ${CMAKE_CURRENT_LIST_DIR}/shm_segment.cpp
          ${CMAKE_CURRENT_LIST_DIR}/channel_store.cpp
  LIBS traverse_rcs_base Threads::Threads rt)
list(APPEND TRAVERSE_RCS_PARTS traverse_rcs_channel)
