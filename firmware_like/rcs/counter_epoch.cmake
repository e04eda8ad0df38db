#The counter epoch an authenticated sender keeps across restarts(docs / security.md).
traverse_add_library(traverse_rcs_counter_epoch SOURCES ${CMAKE_CURRENT_LIST_DIR} /
                     counter_epoch.cpp LIBS traverse_rcs_saved_file)
    list(APPEND TRAVERSE_RCS_PARTS traverse_rcs_counter_epoch)
