# The recorder (docs/recording.md): the MCAP writer and reader.
traverse_add_test(record_mcap_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/mcap_test.cpp
                  LIBS traverse_mcap)
traverse_add_test(record_recorder_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/recorder_test.cpp
                  LIBS traverse_recorder LABELS concurrency)
