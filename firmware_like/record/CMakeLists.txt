# The recorder (docs/recording.md; issue 28, paper section 6.1): the MCAP writer the vehicle runs
# (fixed memory, no allocation after open) and our MCAP reader for replay and the tests.
traverse_add_library(traverse_mcap
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/mcap_format.cpp ${CMAKE_CURRENT_SOURCE_DIR}/mcap_writer.cpp
          ${CMAKE_CURRENT_SOURCE_DIR}/mcap_reader.cpp
  LIBS traverse::zstd traverse::lz4)
# The recorder itself: the catalog's schemas, the ring and the writer thread.
traverse_add_library(traverse_recorder
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/message_schema.cpp ${CMAKE_CURRENT_SOURCE_DIR}/recorder.cpp
  LIBS traverse_mcap traverse_msg traverse_msg_schema traverse_rcs_channel traverse_rcs_thread_start
       Threads::Threads)
